"""Wall-clock cost of the stages of a loop (no ROS here): where a simulated second goes."""
import time

import numpy as np


class StageTimer:
    """Accumulates wall time [s] per named stage, per loop cycle.

    ``start(name)`` ends the running stage and starts ``name``; ``cycle()`` closes one cycle
    (one camera frame) and keeps the sum of each stage in it; ``summary()`` gives the median and
    mean [ms] per cycle of every stage. Time outside any stage is not counted.
    """

    def __init__(self, clock=time.perf_counter):
        self._clock = clock
        self._stage = None        # running stage name
        self._since = 0.0         # [s] its start
        self._cycle = {}          # [s] per stage in the running cycle
        self.cycles = {}          # stage -> list of [s] per closed cycle

    def start(self, name):
        now = self._clock()
        if self._stage is not None:
            self._cycle[self._stage] = self._cycle.get(self._stage, 0.0) + now - self._since
        self._stage, self._since = name, now

    def stop(self):
        """End the running stage (time until the next ``start`` is not counted)."""
        self.start(None)
        self._stage = None

    def cycle(self):
        self.stop()
        for name in set(self.cycles) | set(self._cycle):
            self.cycles.setdefault(name, []).append(self._cycle.get(name, 0.0))
        self._cycle = {}

    def summary(self):
        """{stage: (median [ms], mean [ms])} per cycle, over the closed cycles."""
        return {name: (1e3 * float(np.median(v)), 1e3 * float(np.mean(v)))
                for name, v in sorted(self.cycles.items()) if v}
