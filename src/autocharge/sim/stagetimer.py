"""Wall-clock cost of the stages of a loop (no ROS here): where a simulated second goes."""
import collections
import time

import numpy as np


class StageTimer:
    """Accumulates wall time [s] per named stage, per loop cycle.

    ``start(name)`` ends the running stage and starts ``name``; ``cycle()`` closes one cycle
    (one camera frame) and keeps the sum of each stage in it; ``summary()`` gives the median and
    mean [ms] per cycle of every stage. Time outside any stage is not counted. Only the last
    ``window`` cycles are kept (a run of any length takes bounded memory).
    """

    def __init__(self, clock=time.perf_counter, window=2000):
        self._clock = clock
        self._window = window     # [cycles] kept per stage
        self._stage = None        # running stage name
        self._since = 0.0         # [s] its start
        self._cycle = {}          # [s] per stage in the running cycle
        self.cycles = {}          # stage -> deque of [s] per closed cycle, the last window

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
            self.cycles.setdefault(name, collections.deque(maxlen=self._window)).append(
                self._cycle.get(name, 0.0))
        self._cycle = {}

    def summary(self):
        """{stage: (median [ms], mean [ms])} per cycle, over the kept closed cycles."""
        return {name: (1e3 * float(np.median(v)), 1e3 * float(np.mean(v)))
                for name, v in sorted(self.cycles.items()) if v}
