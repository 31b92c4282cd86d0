"""autocharge.ros.signals (no roscore): a signal that interrupts the main thread while it holds
a lock the shutdown needs does not deadlock it; the shutdown runs once the lock is free."""
import signal
import threading

from autocharge.ros import signals

WAIT = 5.0  # [s] wall clock for the shutdown thread


def test_shutdown_runs_off_the_interrupted_main_thread(monkeypatch):
    topic_lock = threading.Lock()   # stands for a topic's lock that rospy's close() takes
    done = threading.Event()
    ran_in = []

    def shutdown(reason):
        with topic_lock:
            ran_in.append((threading.current_thread().name, reason))
        done.set()

    monkeypatch.setattr(signals.rospy, "signal_shutdown", shutdown)
    with topic_lock:  # the main thread interrupted inside it, as in get_num_connections()
        signals._shutdown_in_thread(signal.SIGINT, None)  # returns: no deadlock
        assert not done.is_set()
    assert done.wait(WAIT)
    assert ran_in == [("shutdown", "signal-%d" % signal.SIGINT)]
