"""A short benchmark (the real launch, real pybullet, a real master per attempt): the runner
produces a valid summary and per-attempt results, and the same poses run as two shards and
merged give the same figures as one run (lockstep makes every attempt repeatable). The docking
quality itself is asserted by the rostests; here the benchmark's plumbing is."""
import glob
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from autocharge.bench.launch import log_problems

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BENCHMARK = os.path.join(ROOT, "scripts", "benchmark")
ATTEMPTS = 3
STOP_START_WAIT = 300.0  # [s] wall clock for the stopped benchmark's first launch to come up
STOP_WAIT = 60.0         # [s] wall clock for it to end after SIGTERM, its launches stopped
# [s] wall clock a node may take to exit on SIGINT in this test: the benchmark records exits
# slower than 2 s (what an idle machine gives: about 0.3 s), but beside a load average of 16
# on 2 cores healthy nodes took 2.1-2.4 s; a node that hangs is escalated to SIGTERM after 15 s
LOADED_SIGINT_EXIT = 10.0
# what does not depend on the wall clock: equal to the last digit, whatever the load and the
# parallelism (the lockstep's start frame has one stamp, each frame one answer, and no state
# newer than a frame reaches the pipeline before its answer)
DETERMINISTIC = ("result", "frames_missed", "start", "phase",
                 "lateral_error", "heading_error", "distance_error",
                 "min_clearance", "pad_along", "pad_across")
# the monitor's own timing: when it judges the end (time, and path_length up to then) and how
# many frames it counted may move by a sample when its streams arrive in another order on a busy
# machine (beside stress-ng: time 17.9 against 18.0 s, 155 against 180 frames; issue 15's
# repeatability, still open for the monitor): compared within these, frames not at all
MONITOR_TIMED = {"time": 0.15, "path_length": 0.001}   # [s], [m]


def benchmark(*args):
    proc = subprocess.run([sys.executable, BENCHMARK] + [str(a) for a in args],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=900)
    assert proc.returncode == 0, proc.stdout.decode()[-3000:]
    return proc.stdout.decode()


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    top = tmp_path_factory.mktemp("bench")
    # the straight-on pose is known to dock; the others are near and off the line
    poses = top / "poses.csv"
    poses.write_text("x,y,yaw\n-2.5,0.0,0.0\n-1.6,-0.3,0.1\n-1.2,0.25,-0.1\n")
    single = benchmark("--poses", poses, "--jobs", 2, "--out", top / "single")
    shards = [top / "shard1", top / "shard2"]
    for k, out in enumerate(shards, 1):
        benchmark("--poses", poses, "--jobs", 1, "--shard", "%d/2" % k, "--out", out)
    merged = benchmark("--merge", shards[0], shards[1], "--out", top / "merged")
    return top, single, merged


def load(folder, name):
    with open(os.path.join(str(folder), name)) as f:
        return json.load(f)


def test_summary_is_valid(runs):
    top, out, _ = runs
    s = load(top / "single", "summary.json")
    assert s["attempts"] == ATTEMPTS
    assert sum(s["outcomes"].values()) == ATTEMPTS
    assert "broken" not in s["outcomes"], s["outcomes"]
    assert 0.0 <= s["success_ci95"][0] <= s["success_rate"] <= s["success_ci95"][1] <= 1.0
    assert s["charged"] >= 1  # the straight-on start
    assert s["lateral_error"]["median"] <= s["lateral_error"]["p95"] <= s["lateral_error"]["max"]
    assert s["renderer"] == "fast" and s["commit"]
    last = out.strip().splitlines()[-1]
    assert last.startswith("benchmark: attempts %d charged %d" % (ATTEMPTS, s["charged"]))
    assert os.path.getsize(str(top / "single" / "envelope.png")) > 1000


def test_each_attempt_has_its_result(runs):
    top, _, _ = runs
    for i in range(ATTEMPTS):
        r = load(top / "single", "attempt_%03d.json" % i)
        assert r["attempt"] == i
        for key in DETERMINISTIC + tuple(MONITOR_TIMED) + ("frames", "wall_timeouts",
                                                           "real_time_factor", "retries"):
            assert key in r, key
        assert r["frames"] > 0
        # a run that ended as designed: text logs, no ERROR line, every node out on SIGINT
        # (within 2 s when the machine is idle: slower exits are in log_problems)
        folder = top / "single" / "log" / ("%03d" % i) / ("try%d" % r["retries"])
        assert log_problems(str(folder), sigint_exit=LOADED_SIGINT_EXIT) == [], r["log_problems"]
        assert r["retries"] == 0, r["retry_causes"]


def test_shards_are_disjoint_and_complete(runs):
    top, _, _ = runs
    one = sorted(f for f in os.listdir(str(top / "shard1")) if f.startswith("attempt_"))
    two = sorted(f for f in os.listdir(str(top / "shard2")) if f.startswith("attempt_"))
    assert one == ["attempt_000.json", "attempt_002.json"] and two == ["attempt_001.json"]


def test_merged_shards_equal_one_run(runs):
    top, single_out, merged_out = runs
    for i in range(ATTEMPTS):
        a, b = load(top / "single", "attempt_%03d.json" % i), load(top / "merged", "attempt_%03d.json" % i)
        assert {k: a[k] for k in DETERMINISTIC} == {k: b[k] for k in DETERMINISTIC}, i
        for key, tol in MONITOR_TIMED.items():
            assert abs(a[key] - b[key]) <= tol, (i, key, a[key], b[key])
    s, m = load(top / "single", "summary.json"), load(top / "merged", "summary.json")
    for key in ("attempts", "charged", "stopped", "success_rate", "success_ci95", "outcomes"):
        assert s[key] == m[key], key
    for key in ("lateral_error", "heading_error", "distance_error", "pad_offset"):
        assert s[key] == m[key], key
    for key, tol in MONITOR_TIMED.items():
        for stat in s[key]:
            assert abs(s[key][stat] - m[key][stat]) <= tol, (key, stat)
    assert m["shards"] == 2
    # the last line (rounded figures) differs only in the wall-clock real-time factor
    strip = lambda text: text.strip().splitlines()[-1].rsplit(" real_time_factor", 1)[0]
    assert strip(single_out) == strip(merged_out)


def test_a_launch_broken_in_start_up_is_tried_again_then_infrastructure(tmp_path):
    """A docking config roslaunch cannot load breaks every try before the docking starts: the
    attempt is tried --retries more times and then reported as infrastructure with its cause,
    outside the success rate."""
    poses = tmp_path / "poses.csv"
    poses.write_text("x,y,yaw\n-2.5,0.0,0.0\n")
    broken = tmp_path / "broken.yaml"
    broken.write_text("smooth: [unclosed\n")
    out = benchmark("--poses", poses, "--jobs", 1, "--retries", 1, "--docking-config", broken,
                    "--out", tmp_path / "out")
    s = load(tmp_path / "out", "summary.json")
    assert (s["attempts"], s["infrastructure"], s["retries"]) == (0, 1, 1), s
    r = load(tmp_path / "out", "attempt_000.json")
    assert r["result"] == "infrastructure" and len(r["retry_causes"]) == 2, r
    assert "broken.yaml" in r["cause"], r["cause"]  # roslaunch's own words
    assert out.strip().splitlines()[-1].endswith("infrastructure 1")


def test_a_stopped_benchmark_leaves_no_simulation_running(tmp_path):
    """SIGTERM (or Ctrl-C) ends the benchmark, its running launches stopped and no new one
    started: no master or node of it outlives it."""
    poses = tmp_path / "poses.csv"
    # far starts: long dockings, so that the stop comes mid-docking
    poses.write_text("x,y,yaw\n-3.2,0.0,0.0\n-3.2,0.3,-0.1\n-3.2,-0.3,0.1\n-3.2,0.1,0.0\n")
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, BENCHMARK, "--poses", str(poses), "--jobs", "2",
                             "--out", str(out)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + STOP_START_WAIT
    started = lambda: glob.glob(str(out / "log" / "*" / "try0" / "started"))  # noqa: E731
    while not started() and time.monotonic() < deadline:  # stopped mid-docking
        time.sleep(0.2)
    assert started() and running(out, proc.pid), "no docking started"
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(STOP_WAIT) == 130
    assert not running(out, proc.pid), running(out, proc.pid)
    # an attempt that ended before the SIGTERM keeps its result; none was cut short and kept
    for name in (f for f in os.listdir(str(out)) if f.startswith("attempt_")):
        r = load(out, name)
        assert r["result"] != "stopped" and "frames" in r, r


def running(out, benchmark):
    """Command lines of the processes but ``benchmark`` (a pid) that run with the folder
    ``out`` in them."""
    found = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        if int(pid) == benchmark:
            continue
        try:
            with open("/proc/%s/cmdline" % pid, "rb") as f:
                cmd = f.read().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if str(out) in cmd:
            found.append(cmd[:200])
    return found
