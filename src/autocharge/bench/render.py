"""Per-frame cost of the simulated camera's renderers on the same poses (``rosrun autocharge
render_benchmark``): the station 0.3-3 m in front of the camera, off its perpendicular line and
turned, seeded. One core (OpenCV single-threaded, pybullet's TinyRenderer is single-threaded),
the wall time of ``World.render()`` at 640x480 (noise and blur off)."""
import argparse
import time

import cv2
import numpy as np
import pybullet as p

from autocharge import geometry
from autocharge.bench import envelope as bm
from autocharge.sim.world import RENDERERS, World, WorldConfig


def poses(n, seed, low=0.3, high=3.0):
    """``n`` base_link poses with the camera ``low``..``high`` [m] from the tag, the tag in view."""
    env = bm.Envelope(distance_low=low, distance_high=high)
    return bm.sample_start_poses(n, seed, env)


def time_renderer(renderer, start_poses, urdf_dir, width, height, repeat):
    """Wall times [s] of every render: ``repeat`` frames at each pose."""
    cfg = WorldConfig(robot_urdf=urdf_dir + "/robot.urdf", station_urdf=urdf_dir + "/station.urdf",
                      camera_renderer=renderer, camera_width=width, camera_height=height)
    world = World(cfg)
    times = []
    try:
        z = world.base_pose()[2, 3]
        for pose in start_poses:
            p.resetBasePositionAndOrientation(world.robot, [pose.x, pose.y, z],
                                              geometry.quaternion_from_yaw(pose.yaw),
                                              physicsClientId=world.client)
            world.render()  # first frame at a pose: caches warm, not timed
            for _ in range(repeat):
                t0 = time.perf_counter()
                world.render()
                times.append(time.perf_counter() - t0)
    finally:
        world.close()
    return times


def main(argv=None):
    import rospkg
    ap = argparse.ArgumentParser(prog="render_benchmark", description=__doc__)
    ap.add_argument("--poses", type=int, default=40, help="poses (default 40)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the poses (default 1)")
    ap.add_argument("--repeat", type=int, default=5, help="frames timed at each pose (default 5)")
    ap.add_argument("--width", type=int, default=640, help="[px] (default 640)")
    ap.add_argument("--height", type=int, default=480, help="[px] (default 480)")
    a = ap.parse_args(argv)
    cv2.setNumThreads(1)
    urdf = rospkg.RosPack().get_path("autocharge") + "/urdf"
    start = poses(a.poses, a.seed)
    result = {}
    print("%-10s %10s %10s %10s  [ms per frame, %dx%d, %d poses 0.3-3 m, one core]"
          % ("renderer", "median", "p95", "max", a.width, a.height, a.poses))
    for r in RENDERERS:
        t = np.array(time_renderer(r, start, urdf, a.width, a.height, a.repeat)) * 1e3
        result[r] = t
        print("%-10s %10.2f %10.2f %10.2f" % (r, np.median(t), np.percentile(t, 95), t.max()))
    print("render_benchmark: poses %d fast_ms_median %.2f fast_ms_p95 %.2f pybullet_ms_median %.2f "
          "speedup %.1f" % (a.poses, np.median(result["fast"]), np.percentile(result["fast"], 95),
                            np.median(result["pybullet"]),
                            np.median(result["pybullet"]) / np.median(result["fast"])))
    return 0
