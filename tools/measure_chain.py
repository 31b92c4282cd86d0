#!/usr/bin/env python3
"""Measures the robot chain on the simavr bench (firmware ELF on base_bench, serial bridge,
odometry, motor_controller; the parts and their wiring as in test/rostest/robot_chain_*.test)
and prints the figures; it asserts nothing (the rostests do).

1. Step response of the emulated wheels to a cmd_vel step (default 0.05 m/s), with and without
   the controller's dead-band feed-forward, at the thesis's 4.8 V and at 7.4 V: dead time,
   10-90 % rise time, overshoot, settling time of the centred 1 s moving mean into +-10 % of
   the target, and the ripple left after it. Taken from the bench's true wheel speed (STATE lines,
   every 0.1 s of simulated time: times are good to about +-0.05 s).
2. The link at 57600 baud over --link-duration seconds of driving: wheel_encoder messages
   expected (one per 0.1 s of simulated time), sent by the firmware, received on ROS; motor_pwm
   messages published by the controller and frames delivered to the firmware's pty; bytes per
   second each way; the firmware's command timeouts.
3. Recovery from injected faults, --faults times each: pty closed for 1-2 s, reopened; a
   512-byte burst of random bytes towards the bridge, and towards the firmware (then a
   reversal command: how soon the wheels turn back, against the same without the burst).

Needs the workspace environment (`source "$(make -s env | tail -1)"`) and `make firmware`. Uses the
master at ROS_MASTER_URI, starting a roscore on its port if none runs.

  python tools/measure_chain.py [--only step|link|faults] [--json FILE]
"""
import argparse
import json
import math
import os
import random
import shutil
import struct
import subprocess
import sys
import tempfile
import time
from urllib.parse import urlparse

import rosgraph
import rospy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist, Vector3, Vector3Stamped
from rosgraph_msgs.msg import Log

from autocharge.robot_model import package_robot

from autocharge.testing import chain_harness as harness

RIGHT_GAIN = "0.9"        # [-] the bench's right motor 10 % weaker than the left
# (supply [V], dead-band feed-forward [PWM]): the bench's dead band is 194.7 PWM at 4.8 V and
# 100.9 PWM at 7.4 V (its BENCH line)
STEP_CONFIGS = [(4.8, 0), (4.8, 195), (7.4, 0), (7.4, 101)]
LINK_CONFIG = (7.4, 101)
SETTLE_BAND = 0.10        # [-] settling band of the moving mean, relative to the target
MOVING_MEAN = 1.0         # [s] window of the moving mean
STEADY = 3.0              # [s] last part of a step taken as steady state
ENCODER_PERIOD = 0.1      # [s] the firmware's wheel_encoder period
LINK_CAPACITY = 5760.0    # [bytes/s] 57600 baud, 10 bits per byte
OUTAGE = 1.0              # [s] pty closed
GARBAGE_BYTES = 512       # [bytes] per burst
WAIT = 20.0               # [s] host: longest wait for the chain to come up


def step_metrics(samples, t0, target):
    """Step response of one wheel: ``samples`` [(t [s], w [rad/s])] every 0.1 s, step at t0 [s]
    to ``target`` [rad/s]. Returns a dict of times [s] after the step and ratios [-]."""
    # normalised (1 = target), from the last sample before the step on
    s = [(t - t0, w / target) for t, w in samples if t > t0 - ENCODER_PERIOD]
    out = {"target": target}
    moving = [(t, w) for t, w in s if t > 0 and w != 0]
    out["dead_time"] = moving[0][0] if moving else None

    def crossing(level):
        for (ta, wa), (tb, wb) in zip(s, s[1:]):
            if wa < level <= wb:
                return ta + (level - wa) / (wb - wa) * (tb - ta)
        return None
    t10, t90 = crossing(0.1), crossing(0.9)
    out["t90"] = t90
    out["rise_10_90"] = t90 - t10 if t10 is not None and t90 is not None else None
    out["overshoot"] = max(w for _, w in s) - 1.0
    # centred moving mean: the PI's limit cycle on one-tick measurements (period ~0.7 s) keeps
    # the instantaneous speed from ever settling into a narrow band
    h = max(1, int(round(MOVING_MEAN / ENCODER_PERIOD))) // 2
    means = [(s[i][0], sum(w for _, w in s[i - h:i + h + 1]) / (2 * h + 1))
             for i in range(h, len(s) - h)]
    outside = [t for t, m in means if abs(m - 1.0) > SETTLE_BAND]
    if not means or (outside and outside[-1] == means[-1][0]):
        out["settling"] = None  # never settled within the step
    else:
        out["settling"] = outside[-1] if outside else means[0][0]
    end = s[-1][0]
    steady = [w for t, w in s if t >= end - STEADY]
    mean = sum(steady) / len(steady)
    out["steady_mean"] = mean * target
    out["steady_std"] = math.sqrt(sum((w - mean) ** 2 for w in steady) / len(steady)) * target
    out["steady_min"] = min(steady) * target
    out["steady_max"] = max(steady) * target
    return out


def fmt(x, spec="%.2f"):
    return "-" if x is None else spec % x


def dead_time(t):
    """The first STATE line with the wheel turning: resolution one STATE period."""
    return "-" if t is None else ("<= 0.1" if t <= ENCODER_PERIOD + 1e-6 else "%.1f" % t)


class Chain:
    """One run of the chain: roslaunch (odometry + motor_controller), bench, proxy, bridge."""

    def __init__(self, node, supply, deadband):
        self.node = node
        self.tmp = tempfile.mkdtemp(prefix="measure_chain_")
        self.launch = self.bench = self.proxy = self.bridge = None
        try:
            self.launch = subprocess.Popen(["roslaunch", str(harness.CHAIN_LAUNCH),
                                            "deadband_pwm:=%g" % deadband],
                                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                           preexec_fn=harness.die_with_parent)
            self.bench = harness.Bench(["--supply", str(supply), "--right-gain", RIGHT_GAIN])
            self.proxy = harness.PtyProxy(self.bench.pty, os.path.join(self.tmp, "ttyBASE"))
            self.bridge = harness.start_bridge(self.proxy.link_path, quiet=True,
                                               connect_delay=0.0)
            t = time.monotonic()
            while not (node.speeds.since(t) and "motor_pwm" in self.proxy.topic_ids()
                       and self.proxy.to_device.count(self.proxy.topic_ids()["motor_pwm"])):
                if time.monotonic() > t + WAIT:
                    raise harness.HarnessError("the chain did not come up within %g s" % WAIT)
                time.sleep(0.05)
        except BaseException:
            self.close()
            raise
        self.ids = self.proxy.topic_ids()
        self.radius = package_robot().wheel_radius  # [m] the URDF's, as the nodes read it

    def run_for(self, duration, v):
        """Command v [m/s] at 10 Hz for ``duration`` [s] of simulated time; returns the sim
        time [s] of the first command."""
        t0 = self.bench.sim_time()
        while self.bench.sim_time() < t0 + duration:
            self.node.drive(v)
            time.sleep(0.1)
        return t0

    def close(self):
        self.node.drive(0.0)
        for proc in (self.bridge, self.launch):
            if proc is not None:
                harness.stop_process(proc)
        if self.proxy is not None:
            self.proxy.close()
        if self.bench is not None:
            self.bench.stop()
        shutil.rmtree(self.tmp, ignore_errors=True)


class Node:
    """The measuring node's subscriptions and cmd_vel publisher."""

    def __init__(self):
        rospy.init_node("measure_chain", anonymous=True)
        self.encoder, self.speeds, self.pwm = (harness.Recorder(), harness.Recorder(),
                                               harness.Recorder())
        self.rosout, self.diag = harness.Recorder(), harness.Recorder()
        rospy.Subscriber("wheel_encoder", Vector3, self.encoder.put)
        rospy.Subscriber("wheel_speeds", Vector3Stamped, self.speeds.put)
        rospy.Subscriber("motor_pwm", Vector3, self.pwm.put)
        rospy.Subscriber("/rosout", Log, self.rosout.put)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.diag.put)
        self.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)

    def drive(self, v):
        msg = Twist()
        msg.linear.x = v
        self.cmd_pub.publish(msg)


def measure_steps(node, speed, duration):
    results = []
    for supply, deadband in STEP_CONFIGS:
        chain = Chain(node, supply, deadband)
        try:
            chain.run_for(0.5, 0.0)
            t0 = chain.run_for(duration, speed)
            t_end = t0 + duration
            target = speed / chain.radius
            states = chain.bench.states_between(t0 - 0.2, t_end)
            row = {"supply": supply, "deadband_pwm": deadband,
                   "bench_deadband_pwm": chain.bench.header.get("deadband_pwm"),
                   "w_max": chain.bench.header.get("w_max")}
            for k in ("l", "r"):
                row[k] = step_metrics([(s["t"], s["w_" + k]) for s in states], t0, target)
                row[k]["steady_pwm"] = sum(s["duty_" + k] for s in states[-30:]) / len(
                    states[-30:])
            speeds = [m.vector for h, m in node.speeds.since(0.0)
                      if t_end - STEADY <= chain.bench.sim_time(h) <= t_end]
            row["odom_steady_mean"] = [sum(v.x for v in speeds) / len(speeds),
                                       sum(v.y for v in speeds) / len(speeds)]
            results.append(row)
        finally:
            chain.close()
    return results


def print_steps(results, speed, duration):
    print("\n## Step response, cmd_vel %.2f m/s for %.0f s (bench --right-gain %s)\n"
          % (speed, duration, RIGHT_GAIN))
    print("| supply (V) | feed-forward (PWM) | wheel | dead time (s) | rise 10-90 %% (s) | "
          "overshoot (%%) | settling +-%d %% (s) | steady mean +- std (rad/s) | steady min..max "
          "(rad/s) | PWM | wheel_speeds mean (rad/s) |" % (SETTLE_BAND * 100))
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for row in results:
        for i, k in enumerate(("l", "r")):
            m = row[k]
            print("| %.1f | %d | %s | %s | %s | %s | %s | %.2f +- %.2f | %.2f..%.2f | %.0f | %.2f |"
                  % (row["supply"], row["deadband_pwm"], "left" if k == "l" else "right",
                     dead_time(m["dead_time"]), fmt(m["rise_10_90"]),
                     fmt(m["overshoot"] * 100, "%.0f"), fmt(m["settling"], "%.1f"),
                     m["steady_mean"], m["steady_std"], m["steady_min"], m["steady_max"],
                     m["steady_pwm"], row["odom_steady_mean"][i]))
    print("\ntarget %.3f rad/s per wheel; times after the step, simulated clock"
          % results[0]["l"]["target"])


def measure_link(node, speed, duration):
    chain = Chain(*((node,) + LINK_CONFIG))
    try:
        chain.run_for(1.0, speed)
        h0 = time.monotonic()
        s0 = chain.bench.sim_time(h0)
        bytes0 = (chain.proxy.to_host.parser.stats.bytes_in,
                  chain.proxy.to_device.parser.stats.bytes_in)
        chain.run_for(duration, speed)
        h1 = time.monotonic()
        s1 = chain.bench.sim_time(h1)
        time.sleep(0.3)  # what is in flight at h1 arrives
        enc_id, pwm_id = chain.ids["wheel_encoder"], chain.ids["motor_pwm"]
        bytes1 = (chain.proxy.to_host.parser.stats.bytes_in,
                  chain.proxy.to_device.parser.stats.bytes_in)
        sent = chain.proxy.to_host.count(enc_id, h0, h1)
        received = len(node.encoder.since(h0, h1))
        arrivals = [h for h, _ in node.encoder.since(h0, h1)]
        gaps = [b - a for a, b in zip(arrivals, arrivals[1:])]
        mean_gap = sum(gaps) / len(gaps)
        published = len(node.pwm.since(h0, h1))
        delivered = chain.proxy.to_device.count(pwm_id, h0, h1)
        timeouts = len([m for _, m in node.rosout.since(h0, h1 + 0.3)
                        if "no motor_pwm for 500 ms" in m.msg])
        # the PWM the firmware applies (STATE) against the last motor_pwm frame delivered
        frames = [(h, struct.unpack("<3d", p)) for h, tid, p in chain.proxy.to_device.frames
                  if tid == pwm_id]
        match = total = 0
        for s in chain.bench.states_between(s0, s1):
            before = [v for h, v in frames if h < s["host"]]
            if before:
                total += 1
                match += int(round(before[-1][0]) == s["duty_l"] * s["dir_l"])
        return {"sim_duration": s1 - s0, "host_duration": h1 - h0,
                "expected": (s1 - s0) / ENCODER_PERIOD, "sent": sent, "received": received,
                "rate": received / (s1 - s0),
                "gap_mean": mean_gap,
                "gap_std": math.sqrt(sum((g - mean_gap) ** 2 for g in gaps) / len(gaps)),
                "gap_max": max(gaps), "pwm_published": published, "pwm_delivered": delivered,
                "firmware_timeouts": timeouts, "duty_match": match / total if total else None,
                "bytes_to_host": (bytes1[0] - bytes0[0]) / (h1 - h0),
                "bytes_to_device": (bytes1[1] - bytes0[1]) / (h1 - h0)}
    finally:
        chain.close()


def print_link(r):
    print("\n## Link at 57600 baud, %.1f s of simulated time (%.1f s host) driving at 7.4 V\n"
          % (r["sim_duration"], r["host_duration"]))
    print("| figure | value |")
    print("| --- | --- |")
    print("| wheel_encoder expected (1 per 0.1 s) / sent by the firmware / received on ROS | "
          "%.0f / %d / %d |" % (r["expected"], r["sent"], r["received"]))
    print("| wheel_encoder rate on ROS (Hz) | %.2f |" % r["rate"])
    print("| arrival interval on ROS: mean +- std, max (s) | %.3f +- %.3f, %.3f |"
          % (r["gap_mean"], r["gap_std"], r["gap_max"]))
    print("| motor_pwm published by the controller / frames delivered to the firmware | %d / %d |"
          % (r["pwm_published"], r["pwm_delivered"]))
    print("| STATE lines whose PWM equals the last delivered motor_pwm | %s |"
          % fmt(None if r["duty_match"] is None else 100 * r["duty_match"], "%.1f %%"))
    print("| firmware command timeouts while driving | %d |" % r["firmware_timeouts"])
    print("| link use firmware -> host / host -> firmware (bytes/s of %.0f) | %.0f / %.0f |"
          % (LINK_CAPACITY, r["bytes_to_host"], r["bytes_to_device"]))


def measure_faults(node, speed, repeats):
    chain = Chain(*((node,) + LINK_CONFIG))
    out = {"unplug_stop": [], "reopen": [], "reopen_drive": [], "garbage_host": [],
           "garbage_host_gap": [], "reverse_clean": [], "reverse_garbage": []}
    enc_id = chain.ids["wheel_encoder"]
    try:
        for i in range(repeats):
            chain.run_for(1.5, speed)
            t_unplug = chain.proxy.unplug()
            s_unplug = chain.bench.sim_time(t_unplug)
            # outages spread over the bridge's reconnect_interval (1 s): it retries on a grid
            end = t_unplug + OUTAGE * (1.0 + i / max(1, repeats))
            while time.monotonic() < end:
                node.drive(speed)
                time.sleep(0.1)
            t_plug = chain.proxy.plug()
            s_plug = chain.bench.sim_time(t_plug)
            stop = [s for s in chain.bench.states_between(s_unplug, s_plug)
                    if s["duty_l"] == 0 and s["duty_r"] == 0]
            out["unplug_stop"].append(stop[0]["t"] - s_unplug if stop else None)
            chain.run_for(3.0, speed)
            got = node.encoder.since(t_plug)
            out["reopen"].append(got[0][0] - t_plug if got else None)
            drive = [s for s in chain.bench.states_between(s_plug)
                     if s["duty_l"] > 0 and s["duty_r"] > 0]
            out["reopen_drive"].append(drive[0]["t"] - s_plug if drive else None)

            rng = random.Random(100 + i)
            t_inj = time.monotonic()
            chain.proxy.inject(to_host=bytes(rng.randrange(256) for _ in range(GARBAGE_BYTES)))
            chain.run_for(2.0, speed)
            frames = chain.proxy.to_host.times(enc_id, t_inj)
            after = node.encoder.since(frames[0]) if frames else []
            out["garbage_host"].append(after[0][0] - t_inj if after else None)
            arrivals = [h for h, _ in node.encoder.since(t_inj - 1.0, t_inj + 2.0)]
            out["garbage_host_gap"].append(max(b - a for a, b in zip(arrivals, arrivals[1:])))

            for key, garbage in (("reverse_clean", False), ("reverse_garbage", True)):
                if garbage:
                    chain.proxy.inject(to_device=bytes(rng.randrange(256)
                                                       for _ in range(GARBAGE_BYTES)))
                t0 = chain.run_for(2.0, -speed)
                back = [s for s in chain.bench.states_between(t0) if s["w_l"] < 0 and s["w_r"] < 0]
                out[key].append(back[0]["t"] - t0 if back else None)
                chain.run_for(1.5, speed)
        out["lost_to_device"] = chain.proxy.lost_to_device
    finally:
        chain.close()
    return out


def print_faults(r):
    def row(name, values):
        ok = [v for v in values if v is not None]
        print("| %s | %s | %s |" % (name, " ".join(fmt(v, "%.2f") for v in values),
                                    fmt(max(ok) if ok else None)))
    print("\n## Recovery from injected faults (7.4 V, driving at 0.05 m/s)\n")
    print("| fault: time measured | each run (s) | worst (s) |")
    print("| --- | --- | --- |")
    row("pty closed: motors stopped by the firmware (sim, STATE grid 0.1 s)", r["unplug_stop"])
    row("pty closed 1-2 s, reopened: first wheel_encoder on ROS (host)", r["reopen"])
    row("pty closed 1-2 s, reopened: motors driving again (sim)", r["reopen_drive"])
    row("%d random bytes to the bridge: first wheel_encoder behind them (host)" % GARBAGE_BYTES,
        r["garbage_host"])
    row("%d random bytes to the bridge: longest wheel_encoder gap (host)" % GARBAGE_BYTES,
        r["garbage_host_gap"])
    row("reversal command, clean link: wheels turning back (sim)", r["reverse_clean"])
    row("%d random bytes to the firmware, then reversal: wheels turning back (sim)"
        % GARBAGE_BYTES, r["reverse_garbage"])


def ensure_master():
    """A roscore on ROS_MASTER_URI's port if no master answers there; returns it or None."""
    if rosgraph.is_master_online():
        return None
    port = urlparse(rosgraph.get_master_uri()).port or 11311
    core = subprocess.Popen(["roscore", "-p", str(port)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, preexec_fn=harness.die_with_parent)
    deadline = time.monotonic() + WAIT
    while not rosgraph.is_master_online():
        if time.monotonic() > deadline:
            harness.stop_process(core)
            sys.exit("no ROS master at %s" % rosgraph.get_master_uri())
        time.sleep(0.2)
    return core


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--only", choices=("step", "link", "faults"), help="one part only")
    p.add_argument("--speed", type=float, default=0.05, help="cmd_vel step [m/s]")
    p.add_argument("--step-duration", type=float, default=10.0, help="[s] per step response")
    p.add_argument("--link-duration", type=float, default=30.0, help="[s] link measurement")
    p.add_argument("--faults", type=int, default=3, help="repeats of each fault")
    p.add_argument("--json", help="write the figures to this file too")
    a = p.parse_args()
    core = ensure_master()
    figures = {}
    try:
        node = Node()
        if a.only in (None, "step"):
            figures["step"] = measure_steps(node, a.speed, a.step_duration)
            print_steps(figures["step"], a.speed, a.step_duration)
        if a.only in (None, "link"):
            figures["link"] = measure_link(node, a.speed, a.link_duration)
            print_link(figures["link"])
        if a.only in (None, "faults"):
            figures["faults"] = measure_faults(node, a.speed, a.faults)
            print_faults(figures["faults"])
    finally:
        rospy.signal_shutdown("done")
        if core is not None:
            harness.stop_process(core)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(figures, f, indent=1)


if __name__ == "__main__":
    main()
