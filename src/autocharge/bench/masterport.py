"""Ports for ROS masters that no other process can take between their choice and the master's
bind (no rospy here).

A port handed out by ``bind(0)`` lies in the kernel's ephemeral range, from which every
outgoing connection and every node's own server (rospy binds port 0) draws its local port: in
the time between closing the probe and the master's bind, any of them may take it. A master
port here comes from below that range, where the kernel never picks a port by itself, and is
reserved for as long as the run holds it by an exclusive lock on a file named after it
(``flock``: across processes, and released by the kernel when the holder dies, however it
dies), so two runs on one machine never choose the same port. A port some other program
listens on is skipped (it fails the bind probe).
"""
import errno
import fcntl
import os
import random
import socket
import tempfile

EPHEMERAL_RANGE_FILE = "/proc/sys/net/ipv4/ip_local_port_range"
DEFAULT_EPHEMERAL_LOW = 32768  # Linux's default low end, when the file cannot be read
PORT_LOW = 20000               # ports are chosen from [PORT_LOW, the ephemeral range's low end)
MIN_PORTS = 1000               # fewer ports than this below the range: PORT_LOW is moved down
LOCK_DIR = os.path.join(tempfile.gettempdir(), "autocharge-master-ports")


def ephemeral_low(path=EPHEMERAL_RANGE_FILE):
    """The lowest port the kernel gives out by itself (ip_local_port_range's first value)."""
    try:
        with open(path) as f:
            return int(f.read().split()[0])
    except (OSError, ValueError, IndexError):
        return DEFAULT_EPHEMERAL_LOW


def port_range(low_ephemeral=None):
    """[low, high) of the ports a master may get: below the ephemeral range, above 1024."""
    high = ephemeral_low() if low_ephemeral is None else low_ephemeral
    low = PORT_LOW if high - PORT_LOW >= MIN_PORTS else max(1025, high - MIN_PORTS)
    if high - low < 1:
        raise RuntimeError("no port below the ephemeral range (it starts at %d)" % high)
    return low, high


def _bindable(port):
    """True when nothing listens on ``port``: the master's XML-RPC server binds all interfaces
    with SO_REUSEADDR, so the probe does the same."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind(("", port))
        except OSError:
            return False
    return True


class MasterPort:
    """A reserved master port: ``port`` (int), ``uri`` (``http://127.0.0.1:<port>``). Hold the
    object (or use it as a context manager) for as long as the master runs; ``release()``
    frees the reservation. Raises RuntimeError when every port of the range is taken."""

    def __init__(self, lock_dir=LOCK_DIR, rng=None):
        os.makedirs(lock_dir, exist_ok=True)
        low, high = port_range()
        ports = list(range(low, high))
        (rng or random.Random()).shuffle(ports)  # runs started together spread at once
        self._lock = None
        for port in ports:
            lock = open(os.path.join(lock_dir, "%d.lock" % port), "a")
            try:
                fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as e:
                lock.close()
                if e.errno in (errno.EAGAIN, errno.EACCES):
                    continue  # another run holds it
                raise
            if _bindable(port):
                self._lock, self.port = lock, port
                break
            lock.close()  # some other program listens there
        if self._lock is None:
            raise RuntimeError("no free master port in %d-%d" % (low, high - 1))
        self.uri = "http://127.0.0.1:%d" % self.port

    def release(self):
        if self._lock is not None:
            self._lock.close()  # closing the file drops the flock
            self._lock = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()

    def __del__(self):
        self.release()
