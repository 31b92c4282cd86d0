"""One simulated docking run as a child process: roslaunch of launch/sim_docking.launch with
its own ROS master on a free port, so several runs can go at once. Shared by ``run_demo`` and
``benchmark`` (no rospy here: it only starts processes)."""
import json
import os
import socket
import subprocess
import time

POLL = 0.2  # [s] wall clock between two looks at the run


def free_port():
    """A TCP port free on the loopback interface now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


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
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_LOG_DIR=log_dir)
    os.makedirs(log_dir, exist_ok=True)
    # the firmware drive's serial line: one per run, so that runs in parallel do not share it
    cmd = ["roslaunch", "-p", str(port), "autocharge", "sim_docking.launch",
           "start_x:=%.6f" % x, "start_y:=%.6f" % y, "start_yaw:=%.6f" % yaw,
           "result_file:=" + result_file, "shutdown_on_result:=true",
           "serial_link:=" + os.path.join(os.path.abspath(log_dir), "base_serial")] + list(launch_args)
    proc = subprocess.Popen(cmd, env=env, stdout=stdout or subprocess.DEVNULL,
                            stderr=subprocess.STDOUT)
    deadline = None if timeout is None else time.monotonic() + timeout
    while True:
        try:
            proc.wait(timeout=POLL)
            return True
        except subprocess.TimeoutExpired:
            pass
        if teardown is not None and _result_written(result_file):
            teardown.append(proc)
            return True
        if deadline is not None and time.monotonic() > deadline:
            proc.kill()
            proc.wait()
            return False
