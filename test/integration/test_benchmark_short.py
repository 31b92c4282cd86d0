"""A short benchmark run (the real launch, real pybullet, a real master per attempt): the
runner must produce a valid summary and per-attempt results. The docking quality itself is
asserted by the rostests; here the benchmark's plumbing is."""
import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ATTEMPTS = 2


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    # the straight-on pose is known to dock; the second is drawn by the seed
    poses = out / "poses.csv"
    poses.write_text("x,y,yaw\n-2.5,0.0,0.0\n-1.6,-0.3,0.1\n")
    proc = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "benchmark"),
                           "--poses", str(poses), "--jobs", "2", "--out", str(out)],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=900)
    return out, proc


def test_runner_exits_cleanly(run):
    _, proc = run
    assert proc.returncode == 0, proc.stdout.decode()[-3000:]


def test_summary_is_valid(run):
    out, proc = run
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    assert s["attempts"] == ATTEMPTS
    assert sum(s["outcomes"].values()) == ATTEMPTS
    assert "broken" not in s["outcomes"], s["outcomes"]
    assert 0.0 <= s["success_ci95"][0] <= s["success_rate"] <= s["success_ci95"][1] <= 1.0
    assert s["docked"] >= 1  # the straight-on start
    assert s["lateral_error"]["median"] <= s["lateral_error"]["p95"] <= s["lateral_error"]["max"]
    last = proc.stdout.decode().strip().splitlines()[-1]
    assert last.startswith("benchmark: attempts %d docked %d" % (ATTEMPTS, s["docked"]))
    assert os.path.getsize(os.path.join(out, "envelope.png")) > 1000


def test_each_attempt_has_its_result(run):
    out, _ = run
    for i in range(ATTEMPTS):
        with open(os.path.join(out, "attempt_%03d.json" % i)) as f:
            r = json.load(f)
        assert r["attempt"] == i
        for key in ("result", "start", "lateral_error", "heading_error", "distance_error",
                    "time", "path_length", "min_clearance", "frames", "frames_missed"):
            assert key in r, key
        assert r["frames"] > 0
