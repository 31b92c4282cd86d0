"""``dock`` command: send a docking (or undocking) goal to the docking node and follow it.

    rosrun autocharge dock --id station [--max-time 120]
    rosrun autocharge dock --undock [--id station] [--max-time 30]

Prints the goal's feedback when its state changes (and every ``--every`` seconds), then the
result. Exit status 0 on success, 1 on a failure (the error code is printed), 2 when no action
server answered within 20 s of wall clock. CTRL-C cancels the goal (the robot stops) and exits
with 1.
"""
import argparse
import math

import time

import actionlib
import rospy

from autocharge.msg import DockAction, DockGoal, DockResult, UndockAction, UndockGoal

SERVER_WAIT = 20.0   # [s] wall clock to wait for the action server
CANCEL_DELAY = 0.3   # [s] wall clock for the cancel to go out before the process ends


def code_name(result_type, code):
    """The name of an error_code constant (e.g. FAILED_TO_DETECT_DOCK)."""
    names = [n for n in dir(result_type) if n.isupper() and getattr(result_type, n) == code]
    return names[0] if names else str(code)


def wait_for_server(client, timeout):
    """Wait up to ``timeout`` [s] of wall clock for the action server (actionlib's own timeout
    runs on ROS time, which a simulation may run faster or hold)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not rospy.is_shutdown():
        if client.wait_for_server(rospy.Duration(0.05)):
            return True
    return False


def describe(fb, undock):
    """One line of feedback for a person."""
    if undock:
        return "%-22s t %6.1f s  distance %.3f m" % (fb.phase, fb.undocking_time, fb.distance)
    return ("%-18s t %6.1f s  distance %.3f m  angle %6.2f deg  orientation %6.2f deg  retries %d"
            % (fb.phase, fb.docking_time, fb.distance, math.degrees(fb.angle),
               math.degrees(fb.orientation), fb.num_retries))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--id", default="", help="dock id in the dock database (needed to dock)")
    ap.add_argument("--undock", action="store_true", help="undock instead (--id optional)")
    ap.add_argument("--max-time", type=float, default=0.0,
                    help="[s] longest the goal may take; 0 = the node's default")
    ap.add_argument("--every", type=float, default=2.0, help="[s] print feedback at least this often")
    ap.add_argument("--server", default="", help="action name (default dock_robot / undock_robot)")
    a = ap.parse_args(rospy.myargv()[1:] if argv is None else argv)
    if not a.undock and not a.id:
        ap.error("--id is needed to dock")
    # CTRL-C raises here instead of shutting rospy down: the cancel must still get out
    rospy.init_node("dock_client", anonymous=True, disable_signals=True)
    if a.undock:
        name, action, goal = a.server or "undock_robot", UndockAction, UndockGoal(a.id, a.max_time)
    else:
        name, action, goal = a.server or "dock_robot", DockAction, DockGoal(a.id, a.max_time)
    client = actionlib.SimpleActionClient(name, action)
    if not wait_for_server(client, SERVER_WAIT):
        print("dock: no action server %s within %.0f s" % (rospy.resolve_name(name), SERVER_WAIT))
        return 2
    last = {"phase": None, "t": -math.inf}

    def on_feedback(fb):
        now = rospy.get_time()
        if fb.phase != last["phase"] or now - last["t"] >= a.every:
            print(describe(fb, a.undock), flush=True)
            last.update(phase=fb.phase, t=now)

    client.send_goal(goal, feedback_cb=on_feedback)
    print("dock: %s goal sent to %s" % ("undocking" if a.undock else "docking at " + a.id,
                                        rospy.resolve_name(name)), flush=True)
    try:
        client.wait_for_result()
    except KeyboardInterrupt:
        client.cancel_goal()
        time.sleep(CANCEL_DELAY)
        print("dock: cancelled")
        return 1
    result = client.get_result()
    if result is None:
        print("dock: no result: %s" % client.get_goal_status_text())
        return 1
    print("dock: %s, error_code %s (%d)%s: %s"
          % ("succeeded" if result.success else "failed", code_name(DockResult, result.error_code),
             result.error_code, "" if a.undock else ", %d retries" % result.num_retries,
             result.error_msg))
    return 0 if result.success else 1
