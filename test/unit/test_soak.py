"""The soak's bookkeeping (autocharge.bench.soak): /proc figures, growth against the bars, ERROR lines
in logs of each format ROS 1 writes, and the summary."""
import os

import pytest

from autocharge.bench import soak


def node(pid, rss, fds, threads):
    return {"pid": pid, "rss_mb": rss, "fds": fds, "threads": threads}


def test_proc_stats_of_this_process():
    s = soak.proc_stats(os.getpid())
    assert s["rss_mb"] > 1.0 and s["fds"] >= 3 and s["threads"] >= 1
    opened = open(os.devnull)
    try:
        assert soak.proc_stats(os.getpid())["fds"] == s["fds"] + 1
    finally:
        opened.close()


def test_proc_stats_of_a_process_that_is_gone(tmp_path):
    assert soak.proc_stats(999999999) is None
    assert soak.proc_stats(1, proc=str(tmp_path)) is None


def test_proc_stats_reads_status_and_fd(tmp_path):
    (tmp_path / "42" / "fd").mkdir(parents=True)
    for i in range(5):
        (tmp_path / "42" / "fd" / str(i)).write_text("")
    (tmp_path / "42" / "status").write_text("Name:\tx\nVmRSS:\t  20480 kB\nThreads:\t7\n")
    assert soak.proc_stats(42, proc=str(tmp_path)) == {"rss_mb": 20.0, "fds": 5, "threads": 7}


def test_growth_against_the_bars():
    start = {"/a": node(1, 100.0, 20, 5), "/b": node(2, 50.0, 10, 4), "/c": node(3, 10.0, 5, 2),
             "/d": node(4, 10.0, 5, 2)}
    end = {"/a": node(1, 100.0 + soak.RSS_GROWTH_LIMIT, 20, 5),       # at the bar: passes
           "/b": node(2, 50.0 + soak.RSS_GROWTH_LIMIT + 0.01, 11, 3),  # over in all three
           "/c": node(33, 10.0, 5, 2)}                               # restarted; /d gone
    g = soak.growth(start, end)
    assert g["/a"]["over"] == [] and g["/a"]["rss_mb"] == pytest.approx(soak.RSS_GROWTH_LIMIT)
    assert g["/b"]["over"] == ["rss_mb", "fds", "threads"]
    assert g["/b"]["fds"] == 1 and g["/b"]["threads"] == -1
    assert g["/c"]["over"] == ["gone"] and g["/d"]["over"] == ["gone"]


def test_scan_logs_finds_every_format(tmp_path):
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "docking-6.log").write_text(
        "[rosout][INFO] 2026-12-19 21:54:33,309: fine\n"
        "[rospy.topics][ERROR] 2026-12-19 21:54:33,309: bad callback\n"
        "[rospy.internal][WARNING] 2026-12-19 22:30:12,983: Unknown error initiating TCP/IP "
        "socket to vm:39949 (http://vm:46861/): Traceback (most recent call last):\n")
    (tmp_path / "run" / "rosout.log").write_text(
        "1.8 INFO /soak [a.py:1(f)] [topics: /rosout] the word ERROR in a message\n"
        "1.8 ERROR /soak [a.py:1(f)] [topics: /rosout] an error\n"
        "73.2 FATAL /bridge [b.py:2(g)] [topics: /rosout] fatal\n")
    screen = tmp_path / "launch.log"
    screen.write_text("[INFO] [1797717273.31, 73.2]: ok\n[WARN] [1.0, 2.0]: warned\n"
                      "[ERROR] [1797717273.31, 73.2]: bad\nTraceback (most recent call last):\n"
                      "error_code FAILED_TO_DETECT_DOCK\n")
    hits = soak.scan_logs([str(tmp_path / "run"), str(screen)])
    assert sorted((os.path.basename(p), i) for p, i, _ in hits) == [
        ("docking-6.log", 2), ("launch.log", 3), ("launch.log", 4), ("rosout.log", 2),
        ("rosout.log", 3)]


def test_log_lines_split_at_the_shutdown(tmp_path):
    log = tmp_path / "a.log"
    log.write_text("[ERROR] [1.0]: while running\n[INFO] [2.0]: ok\n")
    marks = soak.log_marks([str(tmp_path)])
    with open(str(log), "a") as f:
        f.write("[ERROR] [3.0]: at shutdown\n")
    (tmp_path / "new.log").write_text("[ERROR] [4.0]: a file of the shutdown\n")
    running, stopping = soak.split_by_marks(soak.scan_logs([str(tmp_path)]), marks)
    assert [line for _, _, line in running] == ["[ERROR] [1.0]: while running"]
    assert [line for _, _, line in stopping] == ["[ERROR] [3.0]: at shutdown",
                                                 "[ERROR] [4.0]: a file of the shutdown"]


def cycle(i, dock=True, charging=True, undock=True, errors=()):
    return {"cycle": i, "dock_success": dock, "charging": charging, "undock_success": undock,
            "dock_result": "NONE" if dock else "TIMEOUT", "undock_result": "NONE" if undock
            else "FAILED_TO_CONTROL", "dock_sim_time": 20.0 + i, "errors": list(errors)}


def test_summary_of_a_clean_soak():
    nodes = {"/a": node(1, 100.0, 20, 5)}
    s = soak.summarize([cycle(1), cycle(2), cycle(3)], nodes, {"/a": node(1, 101.0, 20, 5)},
                       [], 30.0)
    assert s["ok"] and s["passed"] == 3 and s["charged"] == 3 and s["undocked"] == 3
    assert s["outcomes"] == {"NONE/NONE": 3} and s["failed_cycles"] == []
    assert s["dock_sim_time_median"] == 22.0
    assert s["cycle_wall_first"] is None or s["cycle_wall_first"] >= 0.0
    assert s["rss_growth_max_mb"] == pytest.approx(1.0) and s["rss_growth_max_node"] == "/a"
    line = soak.summary_line(s)
    assert line.startswith("soak: cycles 3 passed 3 charged 3 undocked 3 "
                           "rss_growth_max_mb 1.00 (/a)")
    assert line.endswith("ok yes")


def test_summary_flags_failures_growth_and_error_lines():
    start = {"/a": node(1, 100.0, 20, 5)}
    warm = {"/a": node(1, 104.0, 20, 5)}
    end = {"/a": node(1, 106.0, 20, 5)}
    cycles = [cycle(1), cycle(2, charging=False), cycle(3, undock=False), cycle(4, errors=["x"])]
    s = soak.summarize(cycles, start, end, [], 60.0, baseline=warm)
    assert s["passed"] == 1 and s["failed_cycles"] == [2, 3, 4]
    assert s["charged"] == 3 and s["undocked"] == 3 and not s["ok"]
    # judged from the baseline (2 MB), the growth from the start beside it (6 MB)
    assert s["growth"]["/a"]["rss_mb"] == pytest.approx(2.0) and not s["over_bars"]
    assert s["growth_from_start"]["/a"]["rss_mb"] == pytest.approx(6.0)
    clean = [cycle(1)]
    assert not soak.summarize(clean, start, end, [], 1.0)["ok"]  # 6 MB from the start
    hits = [("/x/rosout.log", 3, "1.0 ERROR /n [f] bad")]
    s = soak.summarize(clean, start, start, hits, 1.0)
    assert not s["ok"] and s["error_lines"] == 1
    assert s["error_examples"] == ["rosout.log:3: 1.0 ERROR /n [f] bad"]
    s = soak.summarize(clean, start, start, [], 1.0, shutdown_lines=hits)
    assert s["ok"] and s["shutdown_error_lines"] == 1  # reported, apart from the bar
