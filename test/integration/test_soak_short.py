"""A short soak (the real launch, one master, three dock / undock cycles through the action
servers from teleported start poses): every cycle charges and undocks, the per-cycle and
per-node records are written, and no log has an ERROR line while the launch runs. The growth
bars are the long soak's to measure (docs/testing.md), not asserted over three cycles. Every
goal is bounded in sim time (the docking node's limits); the subprocess timeout is a backstop."""
import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SOAK = os.path.join(ROOT, "scripts", "soak")
CYCLES = 3
NODES = ("/pybullet_bridge", "/docking", "/tag_detector", "/dock_monitor", "master")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("soak")
    proc = subprocess.run([sys.executable, SOAK, "--cycles", str(CYCLES), "--seed", "1",
                           "--stats-every", "1", "--out", str(out)],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=900)
    text = proc.stdout.decode()
    assert proc.returncode in (0, 1), text[-3000:]  # 2: the launch did not come up
    return out, text


def lines(path):
    with open(str(path)) as f:
        return [json.loads(line) for line in f if line.strip()]


def test_every_cycle_charged_and_undocked(run):
    out, text = run
    cycles = lines(out / "cycles.jsonl")
    assert [c["cycle"] for c in cycles] == list(range(1, CYCLES + 1))
    for c in cycles:
        assert c["errors"] == [], c
        assert c["dock_success"] and c["charging"] and c["undock_success"], c
        assert c["dock_result"] == "NONE" and c["undock_result"] == "NONE"
        assert not c["charging_after_undock"]
        assert 0.0 < c["dock_sim_time"] <= 120.0 and 0.0 < c["undock_sim_time"] <= 30.0
        assert c["dock_wall_time"] > 0.0 and c["undock_wall_time"] > 0.0
    assert len({(c["start"]["x"], c["start"]["y"]) for c in cycles}) == CYCLES
    s = json.loads((out / "summary.json").read_text())
    assert s["cycles"] == s["passed"] == s["charged"] == s["undocked"] == CYCLES
    assert text.strip().splitlines()[-1].startswith(
        "soak: cycles %d passed %d charged %d undocked %d" % ((CYCLES,) * 4))


def test_each_start_was_a_teleport(run):
    out, _ = run
    log = (out / "launch.log").read_text()
    assert log.count("pybullet_bridge: teleported") == CYCLES
    assert log.count("pybullet_bridge: reset to the start state") == 1


def test_no_error_line_while_running(run):
    out, _ = run
    s = json.loads((out / "summary.json").read_text())
    assert s["error_lines"] == 0, s["error_examples"]


def test_node_resources_are_sampled(run):
    out, _ = run
    samples = lines(out / "nodes.jsonl")
    assert [x["cycle"] for x in samples] == list(range(0, CYCLES + 1))  # start, each, end
    for x in samples:
        for name in NODES:
            n = x["nodes"][name]
            assert n["pid"] > 0 and n["rss_mb"] > 5.0 and n["fds"] >= 3 and n["threads"] >= 1
    s = json.loads((out / "summary.json").read_text())
    assert set(NODES) <= set(s["growth"]) and set(NODES) <= set(s["nodes"])
