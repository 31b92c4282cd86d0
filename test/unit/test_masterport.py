"""Master ports (autocharge.bench.masterport): below the kernel's ephemeral range, never handed to two
holders at once, across processes, and never one some program listens on (no roscore)."""
import random
import socket
import subprocess
import sys

import pytest

from autocharge.bench import masterport
from autocharge.bench.masterport import MasterPort, port_range

SEED = 7  # the same shuffle in every holder: without the lock they would all pick one port


def test_range_lies_below_the_ephemeral_range():
    assert port_range(32768) == (20000, 32768)
    assert port_range(20500) == (19500, 20500)  # a low range: still MIN_PORTS ports
    low, high = port_range()
    assert high == masterport.ephemeral_low() and high - low >= masterport.MIN_PORTS


def test_ephemeral_low_falls_back(tmp_path):
    assert masterport.ephemeral_low(str(tmp_path / "missing")) == 32768
    f = tmp_path / "range"
    f.write_text("40000\t60999\n")
    assert masterport.ephemeral_low(str(f)) == 40000


def test_a_held_port_is_not_handed_out_again(tmp_path):
    held = [MasterPort(str(tmp_path), random.Random(SEED)) for _ in range(5)]
    ports = [p.port for p in held]
    assert len(set(ports)) == 5
    assert all(port_range()[0] <= p < port_range()[1] for p in ports)
    assert held[0].uri == "http://127.0.0.1:%d" % ports[0]
    held[0].release()
    with MasterPort(str(tmp_path), random.Random(SEED)) as again:
        assert again.port == ports[0]  # released: the first of the shuffle is free again


def test_the_lock_holds_across_processes(tmp_path):
    code = ("import random, sys; from autocharge.bench.masterport import MasterPort; "
            "print(MasterPort(sys.argv[1], random.Random(%d)).port)" % SEED)
    with MasterPort(str(tmp_path), random.Random(SEED)) as mine:
        other = subprocess.run([sys.executable, "-c", code, str(tmp_path)], check=True,
                               stdout=subprocess.PIPE, timeout=60).stdout
        assert int(other) != mine.port
    # the other process has exited: the kernel dropped its lock with it
    with MasterPort(str(tmp_path), random.Random(SEED)) as again:
        assert again.port == mine.port


def test_a_port_someone_listens_on_is_skipped(tmp_path):
    first = MasterPort(str(tmp_path), random.Random(SEED))
    port = first.port
    first.release()
    with socket.socket() as listener:
        listener.bind(("127.0.0.1", port))
        listener.listen(1)
        with MasterPort(str(tmp_path), random.Random(SEED)) as p:
            assert p.port != port


def test_no_port_left_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setattr(masterport, "port_range", lambda: (20000, 20001))
    with MasterPort(str(tmp_path)):
        with pytest.raises(RuntimeError, match="no free master port"):
            MasterPort(str(tmp_path))
