"""``soak``: many dock / undock cycles in ONE simulated launch, through the action servers, from
varied start poses; what an operator who leaves the robot docking unattended wants to know.

    rosrun autocharge soak --cycles 200 --seed 1 --out out/soak

Starts launch/sim_docking.launch (``dock_on_start:=false``: the docking node waits for goals)
with its own master on a reserved port (autocharge.bench.masterport), then per cycle: teleports the
robot (pybullet_bridge's ``~teleport``) to a start pose drawn from the benchmark's envelope
(autocharge.bench.envelope.sample_start_poses with ``--seed``), sends a ``dock_robot`` goal, checks
that the charger says charging (``battery_state``), sends ``undock_robot``. Output in ``--out``:

    cycles.jsonl   one line per cycle: start pose, each goal's result code, sim and wall time,
                   charging, errors
    nodes.jsonl    one line per sample of every node's RSS [MB], open fds and threads (from
                   /proc, pids by the master's getPid): at the start, at the baseline
                   (after --warmup cycles and --warmup-wall seconds), every --stats-every
                   cycles and at the end
    summary.json   the summary (autocharge.bench.soak.summarize), also printed; the last line of the
                   output is autocharge.bench.soak.summary_line's
    launch.log, log/   the launch's output and its ROS logs (scanned for ERROR lines at the end)

Exit status 0 when every cycle passed, no node grew over the bars and no log has an ERROR line;
1 otherwise; 2 when the launch did not come up. Every goal is bounded in sim time (the node's
time limits, or --dock-time / --undock-time); wall-clock limits are only a backstop.
"""
import argparse
import json
import os
import subprocess
import sys
import time
import xmlrpc.client

from autocharge.bench import envelope as bm
from autocharge.bench import soak
from autocharge.bench.masterport import MasterPort
from autocharge.bench.launch import launch_env, stop

NODE = "soak"
UP_TIMEOUT = 180.0       # [s] wall clock for the launch to come up (master, action servers)
SETTLE = 0.3             # [s] sim time after a teleport before the goal (the robot settles,
#                          frames of the new pose reach the pipeline)
WALL_PER_SIM = 20.0      # [-] wall backstop of a goal: this many times its sim time limit ...
WALL_MIN = 300.0         # [s] ... and at least this
CYCLE_POLL = 0.05              # [s] wall clock between two looks at a goal
SAMPLE_SETTLE = 0.5      # [s] wall clock between asking the pids and reading /proc
PID_TRIES = 3            # [-] getPid calls per node before it is taken for gone
PID_RETRY_WAIT = 0.2     # [s] wall clock between them
# [s] wall clock from the start to the baseline at least: the master's XML-RPC calls to the
# nodes while they registered leave kept-alive connections, a thread and a descriptor each in
# the node, that close when rospy's default socket timeout (60 s) runs out
WARMUP_WALL = 90.0


def node_pids(master, caller):
    """{node name: pid} of every node the master knows (as rosnode does: getPid on each node's
    XML-RPC URI), the master itself as ``master``; ``caller`` (this process) left out."""
    pids = {"master": master.getPid()}
    pubs, subs, srvs = master.getSystemState()
    names = {n for _, nodes in pubs + subs + srvs for n in nodes} - {caller}
    for name in sorted(names):
        for _ in range(PID_TRIES):  # a busy node's XML-RPC server may drop one call
            try:
                proxy = xmlrpc.client.ServerProxy(master.lookupNode(name))
                code, _, pid = proxy.getPid(caller)
                proxy("close")()  # the node's thread serving this connection ends
                if code == 1:
                    pids[name] = pid
                break
            except Exception:  # a node going away between the calls: not sampled
                time.sleep(PID_RETRY_WAIT)
    return pids


def sample(master, caller):
    """{node: {pid, rss_mb, fds, threads}} of every node now (read SAMPLE_SETTLE after the
    getPid calls: their connections are closed by then, not counted)."""
    out = {}
    pids = node_pids(master, caller)
    time.sleep(SAMPLE_SETTLE)
    for name, pid in pids.items():
        s = soak.proc_stats(pid)
        if s is not None:
            out[name] = dict(s, pid=pid)
    return out


def start_launch(a, out, port):
    """roslaunch of sim_docking.launch on ``port`` (its output into out/launch.log)."""
    log_dir = os.path.join(out, "log")
    os.makedirs(log_dir, exist_ok=True)
    env = launch_env(port, os.path.abspath(log_dir))
    cmd = ["roslaunch", "-p", str(port.port), "autocharge", "sim_docking.launch",
           "dock_on_start:=false", "dock_id:=" + a.dock,
           "serial_link:=" + os.path.join(os.path.abspath(log_dir), "base_serial")] + a.launch_arg
    logf = open(os.path.join(out, "launch.log"), "w")
    # its own process group: a CTRL-C of the soak reaches it as our SIGINT, not twice
    return subprocess.Popen(cmd, env=env, stdout=logf, stderr=subprocess.STDOUT,
                            preexec_fn=os.setpgrp), log_dir


class Robot:
    """The launch seen from the soak: the bridge's services, the action clients, the charger."""

    def __init__(self, deadline):
        import actionlib
        import rospy
        from sensor_msgs.msg import BatteryState
        from std_srvs.srv import Trigger

        from autocharge.msg import DockAction, UndockAction
        from autocharge.ros.dock_client import wait_for_server
        from autocharge.srv import Teleport
        self.rospy = rospy
        self.battery = None
        rospy.Subscriber("battery_state", BatteryState, self._on_battery, queue_size=1)
        # the goal handles themselves, polled: SimpleActionClient logs an ERROR when the first
        # status of a goal comes in before send_goal has stored its handle (a race in actionlib)
        self.dock = actionlib.ActionClient("dock_robot", DockAction)
        self.undock = actionlib.ActionClient("undock_robot", UndockAction)
        for client in (self.dock, self.undock):
            if not wait_for_server(client, max(1.0, deadline - time.monotonic())):
                raise RuntimeError("no action server %s" % client.ns)
        for name in ("pybullet_bridge/teleport", "pybullet_bridge/reset"):
            rospy.wait_for_service(name, timeout=max(1.0, deadline - time.monotonic()))
        self.teleport = rospy.ServiceProxy("pybullet_bridge/teleport", Teleport)
        self.reset = rospy.ServiceProxy("pybullet_bridge/reset", Trigger)

    def _on_battery(self, msg):
        self.battery = msg

    def charging(self):
        from sensor_msgs.msg import BatteryState
        b = self.battery
        return b is not None and b.power_supply_status in (
            BatteryState.POWER_SUPPLY_STATUS_CHARGING, BatteryState.POWER_SUPPLY_STATUS_FULL)

    def wait_sim(self, seconds, wall_limit):
        """Let ``seconds`` [s] of sim time pass (at most ``wall_limit`` [s] of wall clock)."""
        t0, deadline = self.rospy.get_time(), time.monotonic() + wall_limit
        while self.rospy.get_time() - t0 < seconds and time.monotonic() < deadline:
            time.sleep(CYCLE_POLL)

    def run_goal(self, client, goal, result_type, sim_limit):
        """Send a goal, wait for its end; (success, code name, message, sim [s], wall [s]):
        the code is the result's error_code name (NONE on success), or the goal's status when
        it has no result, or WALL_BACKSTOP."""
        from actionlib import CommState
        from actionlib_msgs.msg import GoalStatus

        from autocharge.ros.dock_client import code_name
        rospy = self.rospy
        t0, w0 = rospy.get_time(), time.monotonic()
        gh = client.send_goal(goal)
        backstop = max(WALL_MIN, WALL_PER_SIM * sim_limit)
        while gh.get_comm_state() != CommState.DONE:
            if time.monotonic() - w0 > backstop:
                gh.cancel()
                return False, "WALL_BACKSTOP", "no result within %.0f s of wall clock" % backstop, \
                    rospy.get_time() - t0, time.monotonic() - w0
            time.sleep(CYCLE_POLL)
        sim, wall = rospy.get_time() - t0, time.monotonic() - w0
        r, status = gh.get_result(), gh.get_goal_status()
        if r is None:
            return False, code_name(GoalStatus, status), gh.get_goal_status_text(), sim, wall
        ok = bool(r.success) and status == GoalStatus.SUCCEEDED
        return ok, code_name(result_type, r.error_code), r.error_msg, sim, wall


def run_cycle(robot, i, pose, a):
    """One cycle: teleport, dock, charging?, undock. The cycle's record (a dict)."""
    from autocharge.msg import DockGoal, DockResult, UndockGoal, UndockResult
    c = {"cycle": i, "start": pose._asdict(), "errors": []}
    try:
        r = robot.teleport(pose.x, pose.y, pose.yaw)
        if not r.success:
            c["errors"].append("teleport: " + r.message)
    except Exception as e:  # rospy.ServiceException and the like: recorded, the soak goes on
        c["errors"].append("teleport: %s" % e)
    robot.wait_sim(SETTLE, 30.0)
    ok, code, msg, sim, wall = robot.run_goal(robot.dock, DockGoal(a.dock, a.dock_time),
                                              DockResult, a.dock_time or 120.0)
    c.update(dock_success=ok, dock_result=code, dock_message=msg, dock_sim_time=sim,
             dock_wall_time=wall, charging=robot.charging(),
             battery=robot.battery.percentage if robot.battery is not None else None)
    if not ok:
        c["errors"].append("dock: %s: %s" % (code, msg))
    elif not c["charging"]:
        c["errors"].append("dock succeeded but battery_state does not say charging")
    elif a.charge_time > 0.0:  # on the charger a while, as a robot that needs the charge
        robot.wait_sim(a.charge_time, max(WALL_MIN, WALL_PER_SIM * a.charge_time))
        c.update(charging_end=robot.charging(), battery_end=robot.battery.percentage)
        if not c["charging_end"]:
            c["errors"].append("stopped charging within %.0f s on the charger" % a.charge_time)
    ok, code, msg, sim, wall = robot.run_goal(robot.undock, UndockGoal("", a.undock_time),
                                              UndockResult, a.undock_time or 30.0)
    c.update(undock_success=ok, undock_result=code, undock_message=msg, undock_sim_time=sim,
             undock_wall_time=wall, charging_after_undock=robot.charging())
    if not ok:
        c["errors"].append("undock: %s: %s" % (code, msg))
    return c


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="soak", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cycles", type=int, default=200, help="dock / undock cycles (default 200)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the start poses (default 1)")
    ap.add_argument("--out", default="out/soak", help="output folder (default out/soak)")
    ap.add_argument("--dock", default="station", help="dock id to dock at (default station)")
    ap.add_argument("--dock-time", type=float, default=0.0,
                    help="[s] sim time limit of each docking; 0 = the node's (120)")
    ap.add_argument("--undock-time", type=float, default=0.0,
                    help="[s] sim time limit of each undocking; 0 = the node's (30)")
    ap.add_argument("--charge-time", type=float, default=0.0,
                    help="[s] sim time to stay on the charger before undocking (default 0: "
                         "undock once charging is confirmed; the battery then runs down "
                         "over a long soak)")
    ap.add_argument("--stats-every", type=int, default=10,
                    help="sample the nodes' resources every N cycles (default 10)")
    ap.add_argument("--warmup", type=int, default=1,
                    help="cycles before the baseline the bars are judged from (default 1; the "
                         "growth from the very start is reported beside it)")
    ap.add_argument("--warmup-wall", type=float, default=WARMUP_WALL,
                    help="[s] wall clock after the start before the baseline (default %.0f: "
                         "rospy's idle XML-RPC connections time out after 60 s)" % WARMUP_WALL)
    ap.add_argument("--launch-arg", action="append", default=[],
                    help="extra roslaunch name:=value (repeatable)")
    return ap.parse_args(argv)


class Sampler:
    """The nodes' resources, sampled by cycle: kept in ``samples`` and appended to
    ``<out>/nodes.jsonl`` (started empty)."""

    def __init__(self, master, caller, out, w0):
        self.master, self.caller, self.w0 = master, caller, w0
        self.path = os.path.join(out, "nodes.jsonl")
        self.samples = []
        open(self.path, "w").close()

    def take(self, label):
        s = sample(self.master, self.caller)
        self.samples.append({"cycle": label, "wall": time.monotonic() - self.w0, "nodes": s})
        with open(self.path, "a") as f:
            f.write(json.dumps(self.samples[-1]) + "\n")
        return s


def wait_until_up(master, proc, deadline, out):
    """True once the launch's master is up with /use_sim_time set; False (and why printed)
    when the launch ended or ``deadline`` (monotonic [s]) passed first."""
    while not (master.is_online() and master.hasParam("/use_sim_time")):
        if time.monotonic() > deadline or proc.poll() is not None:
            print("soak: the launch did not come up (see %s)" % os.path.join(out, "launch.log"))
            return False
        time.sleep(0.2)
    return True


def print_cycle(c, i, a):
    print("soak: cycle %d/%d %s dock %s %.1f s sim %.1f s wall, undock %s %.1f s "
          "sim%s" % (i, a.cycles, "ok" if soak.cycle_ok(c) else "FAILED",
                     c["dock_result"], c["dock_sim_time"], c["dock_wall_time"],
                     c["undock_result"], c["undock_sim_time"],
                     "; " + "; ".join(c["errors"]) if c["errors"] else ""),
          flush=True)


def run_cycles(robot, poses, a, proc, sampler, out):
    """Every cycle (until the launch ends), written to ``<out>/cycles.jsonl`` as it ends;
    returns (cycles, baseline sample or None, its cycle)."""
    cycles, baseline, baseline_cycle = [], None, 0
    start_wall = time.monotonic()
    with open(os.path.join(out, "cycles.jsonl"), "w") as f:
        for i, pose in enumerate(poses, 1):
            if proc.poll() is not None:
                print("soak: the launch ended after %d cycles" % (i - 1), flush=True)
                break
            c = run_cycle(robot, i, pose, a)
            cycles.append(c)
            f.write(json.dumps(c) + "\n")
            f.flush()
            print_cycle(c, i, a)
            if (baseline is None and i >= a.warmup
                    and time.monotonic() - start_wall >= a.warmup_wall and i != a.cycles):
                baseline, baseline_cycle = sampler.take(i), i
            elif a.stats_every > 0 and i % a.stats_every == 0 and i != a.cycles:
                sampler.take(i)
    return cycles, baseline, baseline_cycle


def finish(a, out, proc, log_dir, cycles, samples, wall):
    """Stop the launch, scan its logs, write summary.json and print the report; returns the
    exit status (0: every bar kept). ``samples``: (start, baseline or None, its cycle, end)."""
    import rospy
    start, baseline, baseline_cycle, end = samples
    if baseline is None:  # a run too short for the warm-up: judged from the start
        baseline, baseline_cycle = start, 0
    logs = [log_dir, os.path.join(out, "launch.log")]
    marks = soak.log_marks(logs)  # where the logs stood before the shutdown
    rospy.signal_shutdown("soak ended")
    stop(proc)
    running, stopping = soak.split_by_marks(soak.scan_logs(logs), marks)
    s = soak.summarize(cycles, start, end, running, wall, baseline, stopping)
    s.update(seed=a.seed, warmup=a.warmup, warmup_wall=a.warmup_wall,
             baseline_cycle=baseline_cycle, launch_args=a.launch_arg,
             nodes={n: {"start": start.get(n), "baseline": baseline.get(n), "end": end.get(n)}
                    for n in sorted(set(start) | set(end))})
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(s, f, indent=1)
    report(s)
    return 0 if s["ok"] else 1


def main(argv=None):
    a = parse_args(argv)
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    poses = bm.sample_start_poses(a.cycles, a.seed)
    w0 = time.monotonic()
    port = MasterPort()
    proc, log_dir = start_launch(a, out, port)
    # this process is a node of the launch's master too (its own log beside the launch's)
    os.environ.update(ROS_MASTER_URI=port.uri, ROS_LOG_DIR=log_dir)
    import rosgraph
    import rospy
    master = rosgraph.Master("/" + NODE)
    deadline = time.monotonic() + UP_TIMEOUT
    try:
        if not wait_until_up(master, proc, deadline, out):
            return 2
        rospy.init_node(NODE, disable_signals=True)
        try:
            robot = Robot(deadline)
            robot.reset()
        except Exception as e:
            print("soak: the launch did not come up: %s" % e)
            return 2
        sampler = Sampler(master, rospy.get_name(), out, w0)
        start = sampler.take(0)
        print("soak: %d nodes up after %.1f s; %d cycles from seed %d"
              % (len(start), time.monotonic() - w0, a.cycles, a.seed), flush=True)
        cycles, baseline, baseline_cycle = run_cycles(robot, poses, a, proc, sampler, out)
        end = sampler.take(len(cycles))
        return finish(a, out, proc, log_dir, cycles, (start, baseline, baseline_cycle, end),
                      time.monotonic() - w0)
    finally:
        if not rospy.is_shutdown():
            rospy.signal_shutdown("soak ended")
        stop(proc)
        port.release()


def report(s):
    print("baseline: after cycle %d; growth from it to the end (from the start in summary.json)"
          % s["baseline_cycle"])
    print("%-28s %8s %8s %8s %6s %6s %6s %8s %6s %6s" % (
        "node", "rss0 MB", "rss MB", "grow MB", "fd0", "fd", "dfd", "threads0", "thr", "dthr"))
    for n, d in sorted(s["nodes"].items()):
        b, e = d["baseline"], d["end"]
        if b is None or e is None:
            print("%-28s %s" % (n, "started later" if b is None else "gone"))
            continue
        print("%-28s %8.1f %8.1f %+8.2f %6d %6d %+6d %8d %6d %+6d" % (
            n, b["rss_mb"], e["rss_mb"], e["rss_mb"] - b["rss_mb"], b["fds"], e["fds"],
            e["fds"] - b["fds"], b["threads"], e["threads"], e["threads"] - b["threads"]))
    if s["cycle_wall_first"] is not None:
        print("wall clock per cycle (dock + undock), median of the first / last tenth: "
              "%.1f / %.1f s" % (s["cycle_wall_first"], s["cycle_wall_last"]))
    print("outcomes (dock/undock): %s"
          % ", ".join("%s %d" % kv for kv in sorted(s["outcomes"].items())))
    if s["over_bars"]:
        print("over the bars (RSS > %.0f MB, fds or threads changed): %s" % (
            soak.RSS_GROWTH_LIMIT, ", ".join("%s %s" % (n, "/".join(v))
                                             for n, v in sorted(s["over_bars"].items()))))
    for line in s["error_examples"]:
        print("ERROR line: %s" % line)
    for line in s["shutdown_error_examples"]:
        print("ERROR line at shutdown: %s" % line)
    print(soak.summary_line(s), flush=True)


if __name__ == "__main__":
    sys.exit(main())
