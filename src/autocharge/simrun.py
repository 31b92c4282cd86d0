"""One simulated docking run as a child process: roslaunch of launch/sim_docking.launch with
its own ROS master on a reserved port (autocharge.masterport), so several runs can go at once.
Shared by ``run_demo`` and ``benchmark`` (no rospy here: it only starts processes)."""
import json
import os
import subprocess
import time

from autocharge.masterport import MasterPort

POLL = 0.2  # [s] wall clock between two looks at the run


class Teardown:
    """A launch still stopping its nodes after its result; its master port stays reserved
    until it has ended."""

    def __init__(self, proc, port):
        self.proc, self.port = proc, port

    def wait(self):
        self.proc.wait()
        self.port.release()


def _result_written(path):
    try:
        with open(path) as f:
            json.load(f)
        return True
    except (OSError, ValueError):
        return False


def launch_docking(x, y, yaw, result_file, log_dir, launch_args=(), timeout=None, stdout=None,
                   teardown=None):
    """Run sim_docking.launch from base_link pose (x [m], y [m], yaw [rad]) in world until the
    monitor has written ``result_file`` and ended the launch, or ``timeout`` [s] of wall clock.
    Returns False when it timed out. Extra ``launch_args`` are roslaunch ``name:=value``.
    ``teardown``: a list; when given, the call returns as soon as the result is written and
    appends the launch, still stopping its nodes (about 1.5 s), for the caller to wait for
    later: the next run need not wait for it."""
    port = MasterPort()
    env = dict(os.environ, ROS_MASTER_URI=port.uri, ROS_LOG_DIR=log_dir)
    os.makedirs(log_dir, exist_ok=True)
    # the firmware drive's serial line: one per run, so that runs in parallel do not share it
    cmd = ["roslaunch", "-p", str(port.port), "autocharge", "sim_docking.launch",
           "start_x:=%.6f" % x, "start_y:=%.6f" % y, "start_yaw:=%.6f" % yaw,
           "result_file:=" + result_file, "shutdown_on_result:=true",
           "serial_link:=" + os.path.join(os.path.abspath(log_dir), "base_serial")] + list(launch_args)
    proc = subprocess.Popen(cmd, env=env, stdout=stdout or subprocess.DEVNULL,
                            stderr=subprocess.STDOUT)
    deadline = None if timeout is None else time.monotonic() + timeout
    while True:
        try:
            proc.wait(timeout=POLL)
            port.release()
            return True
        except subprocess.TimeoutExpired:
            pass
        if teardown is not None and _result_written(result_file):
            teardown.append(Teardown(proc, port))
            return True
        if deadline is not None and time.monotonic() > deadline:
            proc.kill()
            proc.wait()
            port.release()
            return False
