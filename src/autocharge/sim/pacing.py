"""Pacing of the simulation against the wall clock (no ROS here)."""


class Pacer:
    """How long to sleep [s, wall clock] so that sim time runs at ``pace`` x real time.

    pace 1.0 = real time, N = N x real time, 0 = as fast as possible (never sleeps). After a
    stall (a slow render, a lockstep wait) longer than ``max_lag`` [s] the pacer re-anchors
    instead of racing to catch up, so sim time never runs in bursts.
    """

    def __init__(self, pace, max_lag=0.1):
        self.pace = pace        # [-] sim seconds per wall second, 0 = unpaced
        self.max_lag = max_lag  # [s] wall-clock lag forgiven by re-anchoring
        self._anchor = None     # (sim time [s], wall time [s]) pacing counts from

    def update(self, sim_time, wall_time):
        """Seconds [wall] to sleep before stepping on from ``sim_time`` [s] at ``wall_time`` [s]."""
        if self.pace <= 0.0:
            return 0.0
        if self._anchor is None:
            self._anchor = (sim_time, wall_time)
            return 0.0
        delay = self._anchor[1] + (sim_time - self._anchor[0]) / self.pace - wall_time
        if delay < -self.max_lag:
            self._anchor = (sim_time, wall_time)
            return 0.0
        return max(0.0, delay)
