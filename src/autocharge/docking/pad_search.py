"""The charger as feedback (no ROS): where to dock again when the robot has arrived but the
charger does not charge, and the per-dock correction learned from where charging began.

A robot whose camera mount, lens or tag placement differs from its model arrives where it
believes the docking point is and may stand beside the pad: the camera measures the station
through the same error it steers by, so no estimate of its own can see it. The charger can.
As commercial docks and Fetch's auto dock do, the docking then searches the pad locally:
it backs off a short way and docks again at the docking point moved by the next offset of a
bounded pattern (``pattern(step, max_offset, max_along)``: the cells of a grid around the first
docking point, ring by ring, sideways and along the dock's axis: a lens or tag size the model
lacks misjudges the distance), until the charger charges, the pattern is exhausted or the time
left cannot fit another cell.

``PadCorrections`` keeps, per dock id, the offset at which charging began (along the line
away from the tag, station y) [m], in a YAML file, so that a docking may start where the last
one charged (opt-in; a reset forgets them). Frames: the dock's station frame
(``autocharge.docking.database``).
"""
import os
from typing import Dict, Tuple

import yaml

from autocharge.config import ConfigError, check
from autocharge.docking.control_law import predict


def pattern(step, max_offset, max_along=0.0):
    """Docking-point offsets (along [m] away from the tag, lateral [m] station y) of the pad
    search after the first docking: the cells of a grid of ``step`` [m] around it, at most
    ``max_along`` [m] along and ``max_offset`` [m] beside, the likeliest first, ring by ring:
    by the distance from the first docking point, then the along neighbours before the lateral
    ones, positive before negative. With max_along 0 (sideways only): (0, +d), (0, -d),
    (0, +2d), (0, -2d), ...; step 0: no search. A grid covers every point of its area within
    step / sqrt(2) of a cell: steps up to 28 mm find a pad of 20 mm radius."""
    step = check("pad_search_step", step, 0.0)
    max_offset = check("pad_search_max", max_offset, 0.0)
    max_along = check("pad_search_along_max", max_along, 0.0)
    if step == 0.0:
        return []
    na, nl = (int(m / step + 1e-9) for m in (max_along, max_offset))
    cells = [(i, j) for i in range(-na, na + 1) for j in range(-nl, nl + 1) if i or j]
    cells.sort(key=lambda ij: (ij[0] ** 2 + ij[1] ** 2, abs(ij[1]), -ij[0], -ij[1]))
    return [(i * step, j * step) for i, j in cells]


def cell_time(config, dock):
    """[s] a cell of the pad search as predicted: back off ``pad_search_backoff`` and approach
    again (each as the final approach from there, ``control_law.predict``), then wait
    ``pad_search_wait``. ``config``: a SmoothDockingConfig, ``dock``: the dock interface."""
    p = dock.docking_pose()
    back = predict(config, dock, p._replace(x=p.x + config.pad_search_backoff))
    return 2.0 * back.time + config.pad_search_wait


class PadSearch:
    """The pad search's progress through ``offsets`` (a pattern()): ``next(t, deadline)``
    [s] -> the next cell's (along [m], lateral [m]), or None when the pattern is exhausted or
    the time to ``deadline`` cannot fit another cell. A cell's time: the longest one so far
    (from its next() to the following), at least ``prior`` [s] (its estimate)."""

    def __init__(self, offsets, prior):
        self.offsets, self.prior = offsets, check("pad cell time", prior, 0.0)
        self.reset()

    def reset(self):
        self.index, self.offset = 0, (0.0, 0.0)  # [-] cells tried, [m] the last one's offset
        self.cell_start, self.cell_time = None, self.prior  # [s]

    def next(self, t, deadline):
        if self.cell_start is not None:
            self.cell_time = max(self.cell_time, t - self.cell_start)
        if self.index >= len(self.offsets) or t + self.cell_time > deadline:
            return None
        self.offset, self.cell_start = self.offsets[self.index], t
        self.index += 1
        return self.offset


def corrections_path(docks_file):
    """The learned offsets' YAML beside a dock database: ``<docks>_pad_offsets.yaml``."""
    return os.path.splitext(docks_file)[0] + "_pad_offsets.yaml"


class PadCorrections:
    """Learned docking-point offsets per dock: ``get(dock_id)`` -> (along [m], lateral [m]),
    (0, 0) when none; ``record(dock_id, along, lateral)`` stores one and writes the file;
    ``reset()`` forgets them all (and writes the empty file; ``reset=True`` at once).
    ``path`` None: kept in memory. A file that cannot be read raises ConfigError."""

    LIMIT = 0.2  # [m] largest offset accepted from the file (larger: a corrupt file)

    def __init__(self, path=None, reset=False):
        self.path = path
        self.offsets: Dict[str, Tuple[float, float]] = {}
        if reset:
            self.reset()
        elif path and os.path.exists(path):
            self.offsets = self._read(path)

    @classmethod
    def _read(cls, path):
        try:
            with open(path) as f:
                data = yaml.safe_load(f) or {}
            return {str(k): (check("along", v["along"], -cls.LIMIT, cls.LIMIT),
                             check("lateral", v["lateral"], -cls.LIMIT, cls.LIMIT))
                    for k, v in (data.get("pad_offsets") or {}).items()}
        except (OSError, yaml.YAMLError, AttributeError, KeyError, TypeError) as e:
            raise ConfigError("pad offsets %s: %s" % (path, e))

    def get(self, dock_id):
        return self.offsets.get(dock_id, (0.0, 0.0))

    def record(self, dock_id, along, lateral):
        self.offsets[dock_id] = (float(along), float(lateral))
        self._write()

    def reset(self):
        self.offsets = {}
        self._write()

    def _write(self):
        if not self.path:
            return
        data = {"pad_offsets": {k: {"along": a, "lateral": y}
                                for k, (a, y) in sorted(self.offsets.items())}}
        tmp = self.path + ".tmp"
        with open(tmp, "w") as f:
            f.write("# docking points learned from where charging began (autocharge.docking."
                    "pad_search):\n# per dock id, along [m] (away from the tag) and lateral [m]"
                    " (station y)\n")
            yaml.safe_dump(data, f, default_flow_style=False)
        os.replace(tmp, self.path)
