"""The soak's bookkeeping (no ROS here; the runner is autocharge.ros.soak_runner): the resources
of a process from /proc, their growth between two samples against the soak's bars, ERROR lines
in a launch's logs, and the summary of the cycles.

A soak runs many dock / undock cycles in one launch; per cycle it records the outcome (a dict,
see ``summarize``), per node (process) its resident memory [MB], open file descriptors and
threads at the start, every few cycles and at the end. It passes when every cycle charged and
undocked, no node grew by more than ``RSS_GROWTH_LIMIT`` nor changed its descriptors or threads
(beyond ``FD_TOLERANCE`` / ``THREAD_TOLERANCE``), and no log holds an ERROR (or FATAL) line.
"""
import os

from autocharge.bench.launch import ERROR_LINE

RSS_GROWTH_LIMIT = 5.0   # [MB] resident memory a node may gain over the soak
FD_TOLERANCE = 0         # [-] open file descriptors a node may gain (or lose)
THREAD_TOLERANCE = 0     # [-] threads a node may gain (or lose)
PAGE_KB = 1024.0         # [kB per MB]



def proc_stats(pid, proc="/proc"):
    """{rss_mb, fds, threads} of process ``pid`` from /proc (resident memory [MB], open file
    descriptors, threads); None when it is gone."""
    try:
        with open(os.path.join(proc, str(pid), "status")) as f:
            status = dict(line.split(":", 1) for line in f if ":" in line)
        fds = len(os.listdir(os.path.join(proc, str(pid), "fd")))
    except (OSError, ValueError):
        return None
    rss_kb = float(status.get("VmRSS", "0 kB").split()[0])
    return {"rss_mb": rss_kb / PAGE_KB, "fds": fds, "threads": int(status["Threads"].strip())}


def growth(start, end):
    """Per node present in ``start``: {rss_mb, fds, threads} of end minus start, the flags
    over the bars (``over``: names of the figures over them; ``gone`` when the node ended or
    its process was replaced). ``start``, ``end``: {node: {pid, rss_mb, fds, threads}}."""
    out = {}
    for node, s in sorted(start.items()):
        e = end.get(node)
        if e is None or e.get("pid") != s.get("pid"):
            out[node] = {"gone": True, "over": ["gone"]}
            continue
        d = {"rss_mb": e["rss_mb"] - s["rss_mb"], "fds": e["fds"] - s["fds"],
             "threads": e["threads"] - s["threads"], "gone": False}
        d["over"] = [k for k, limit in (("rss_mb", RSS_GROWTH_LIMIT), ("fds", FD_TOLERANCE),
                                        ("threads", THREAD_TOLERANCE))
                     if (d[k] > limit if k == "rss_mb" else abs(d[k]) > limit)]
        out[node] = d
    return out


def _files(paths):
    files = []
    for top in paths:
        if os.path.isfile(top):
            files.append(top)
        for root, _, names in os.walk(top):
            files += [os.path.join(root, n) for n in names]
    return sorted(set(files))


def scan_logs(paths):
    """ERROR / FATAL lines (and tracebacks) in every file under ``paths`` (files or folders,
    walked): a list of (path, line number, line without its newline)."""
    hits = []
    for path in _files(paths):
        try:
            with open(path, errors="replace") as f:
                for i, line in enumerate(f, 1):
                    if ERROR_LINE.search(line):
                        hits.append((path, i, line.rstrip("\n")))
        except OSError:
            continue
    return hits


def log_marks(paths):
    """{file: lines it has now} of every file under ``paths`` (as scan_logs walks them)."""
    marks = {}
    for path in _files(paths):
        try:
            with open(path, errors="replace") as f:
                marks[path] = sum(1 for _ in f)
        except OSError:
            continue
    return marks


def split_by_marks(hits, marks):
    """scan_logs' hits split into (those before the marks, those after): the lines written
    while the launch ran, and those of its shutdown."""
    before = [h for h in hits if h[1] <= marks.get(h[0], 0)]
    return before, [h for h in hits if h[1] > marks.get(h[0], 0)]


def cycle_ok(c):
    """A cycle passed: docked and charging, then undocked, without errors."""
    return bool(c.get("dock_success") and c.get("charging") and c.get("undock_success")
                and not c.get("errors"))


def summarize(cycles, start, end, error_lines, wall_time, baseline=None, shutdown_lines=()):
    """The soak's summary dict. ``cycles``: the per-cycle dicts (keys ``dock_success``,
    ``charging``, ``undock_success``, ``dock_result``, ``undock_result``, ``dock_sim_time``,
    ``errors``); ``start``, ``end``: the node samples {node: {pid, rss_mb, fds, threads}} at
    the start and the end; ``baseline``: the sample the bars are judged from (default start;
    the runner takes it after its warm-up cycles); ``error_lines``: scan_logs' list of the lines
    written while the launch ran, ``shutdown_lines`` of those its shutdown wrote (reported
    apart: the soak's bar is on the running system); ``wall_time`` [s]."""
    baseline = start if baseline is None else baseline
    g = growth(baseline, end)
    outcomes = {}
    for c in cycles:
        key = "%s/%s" % (c.get("dock_result", "none"), c.get("undock_result", "none"))
        outcomes[key] = outcomes.get(key, 0) + 1
    passed = sum(1 for c in cycles if cycle_ok(c))
    over = {n: d["over"] for n, d in g.items() if d["over"]}
    rss = [(d["rss_mb"], n) for n, d in g.items() if not d["gone"]]
    dock_times = sorted(c["dock_sim_time"] for c in cycles if c.get("dock_success"))
    # [s] wall clock per cycle, median of the first and of the last tenth: a system that slows
    # down with the run (a list searched each message, say) shows here
    tenth = max(1, len(cycles) // 10)
    walls = [c.get("dock_wall_time", 0.0) + c.get("undock_wall_time", 0.0) for c in cycles]
    return {
        "cycles": len(cycles), "passed": passed,
        "charged": sum(1 for c in cycles if c.get("dock_success") and c.get("charging")),
        "undocked": sum(1 for c in cycles if c.get("undock_success")),
        "outcomes": outcomes,
        "failed_cycles": [c.get("cycle") for c in cycles if not cycle_ok(c)],
        "dock_sim_time_median": dock_times[len(dock_times) // 2] if dock_times else None,
        "cycle_wall_first": _median(walls[:tenth]), "cycle_wall_last": _median(walls[-tenth:]),
        "growth": g, "growth_from_start": growth(start, end), "over_bars": over,
        "rss_growth_max_mb": max(rss)[0] if rss else None,
        "rss_growth_max_node": max(rss)[1] if rss else None,
        "error_lines": len(error_lines),
        "error_examples": _examples(error_lines),
        "shutdown_error_lines": len(shutdown_lines),
        "shutdown_error_examples": _examples(shutdown_lines),
        "wall_time": wall_time,
        "ok": bool(cycles) and passed == len(cycles) and not over and not error_lines,
    }


def _median(values):
    v = sorted(values)
    return v[len(v) // 2] if v else None


def _examples(lines, n=20):
    return ["%s:%d: %s" % (os.path.basename(p), i, line[:300]) for p, i, line in lines[:n]]


def summary_line(s):
    """The soak's last line, one machine-readable summary."""
    return ("soak: cycles %d passed %d charged %d undocked %d rss_growth_max_mb %s (%s) "
            "nodes_over_bars %d error_lines %d shutdown_error_lines %d wall_s %.0f ok %s"
            % (s["cycles"], s["passed"], s["charged"], s["undocked"],
               "%.2f" % s["rss_growth_max_mb"] if s["rss_growth_max_mb"] is not None else "nan",
               s["rss_growth_max_node"] or "-", len(s["over_bars"]), s["error_lines"],
               s["shutdown_error_lines"],
               s["wall_time"], "yes" if s["ok"] else "no"))
