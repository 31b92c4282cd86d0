"""Signals for a node whose main thread does the work (the pybullet bridge's loop publishes,
steps and waits there): rospy's shutdown runs in a thread of its own, not in the interrupted
main thread.

rospy's own handler runs its whole shutdown inside the signal handler, in the main thread,
between two bytecodes of whatever it was doing. Closing a topic takes that topic's lock; if the
main thread was interrupted while holding it (``get_num_connections()``, as the bridge asks
each step), the handler waits for a lock its own thread holds: the node never exits, and
roslaunch escalates to SIGTERM and SIGKILL after 15 s (3 attempts in 200 beside a load average
of 15). Here the handler only starts the shutdown thread and returns; the main loop sees
``rospy.is_shutdown()`` at its next step and ends, and waits for the shutdown to finish
(``wait_for_shutdown``) before it logs its last lines.
"""
import faulthandler
import signal
import threading

import rospy


_threads = []  # the shutdown threads started


def _shutdown_in_thread(sig, _frame):
    t = threading.Thread(target=rospy.signal_shutdown, args=("signal-%d" % sig,),
                         name="shutdown", daemon=True)
    _threads.append(t)
    t.start()


def wait_for_shutdown(timeout):
    """Wait at most ``timeout`` [s] of wall clock for the shutdown threads to finish: the main
    loop, told to stop by a shutdown hook, must not log while rospy closes the topics (its log
    line would reach a closed /rosout before rospy says it is shut down: an ERROR line)."""
    for t in list(_threads):
        t.join(timeout)


def init_node(name):
    """rospy.init_node without rospy's signal handlers; SIGINT and SIGTERM start the shutdown in
    its own thread. On SIGTERM (roslaunch's escalation: no exit within 15 s of SIGINT) every
    thread's traceback goes to stderr first, to show where the node stood."""
    rospy.init_node(name, disable_signals=True)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _shutdown_in_thread)
    faulthandler.register(signal.SIGTERM, all_threads=True, chain=True)
