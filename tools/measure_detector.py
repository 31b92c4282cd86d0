#!/usr/bin/env python3
"""Measures autocharge.perception.detector.TagDetector on independent test images
(autocharge.testing.synthetic: a printed 36h11 tag, 0.15 m, 640x480, 60 deg, 0.3-3.5 m, yaw up to 60
deg, clean / noise / blur, a quarter of them at the image border) and prints the figures of
issue 9's bars; it asserts nothing (test/unit/test_detector_images.py does).

Then the time of detection + pose of one 640x480 frame on one core (cv2.setNumThreads(1)):
each image detected --repeat times, its shortest time kept (the machine is shared: the
shortest is the one least disturbed), then median and 90th percentile over the images.

  python tools/measure_detector.py [--count 300] [--seed 1] [--refinement edge_lines|subpix]
"""
import argparse
import time

import cv2
import numpy as np

from autocharge.testing import synthetic
from autocharge.perception.detector import DetectorConfig, TagDetector


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--count", type=int, default=300, help="images (default 300)")
    ap.add_argument("--seed", type=int, default=1, help="seed of poses and noise (default 1)")
    ap.add_argument("--refinement", default="edge_lines", help="corner_refinement")
    ap.add_argument("--repeat", type=int, default=3, help="timings per image (default 3)")
    args = ap.parse_args()
    cv2.setNumThreads(1)
    cfg = DetectorConfig(corner_refinement=args.refinement)
    k = synthetic.camera_matrix()
    images = list(synthetic.image_set(args.count, args.seed, k))
    detector = TagDetector(cfg)
    results, times = [], []
    for _ in range(3):
        detector.detect(images[0][2], k)                      # warm-up
    for truth, _, image in images:
        shortest = float("inf")
        for _ in range(max(1, args.repeat)):
            start = time.perf_counter()
            dets = detector.detect(image, k)
            shortest = min(shortest, time.perf_counter() - start)
        times.append(shortest)
        det = next((d for d in dets if d.id == 0), None)
        results.append((truth, det.T_best if det is not None and det.T_best is not None
                        else None, det is not None and det.ok))
    print("corner_refinement %s, seed %d" % (cfg.corner_refinement, args.seed))
    print(synthetic.format_score(synthetic.score_poses(results)))
    for name in sorted(synthetic.VARIANTS):
        sub = [r for r, (_, v, _) in zip(results, images) if v == name]
        s = synthetic.score_poses(sub)
        print("  %-5s: pose %.1f %%, confident %.1f %%, range bias %+.3f %%"
              % (name, 100 * s["found"], 100 * s["confident"], 100 * s["range_bias"]))
    ms = 1e3 * np.array(times)
    print("detection + pose, one core: median %.2f ms, 90th percentile %.2f ms (%d frames)"
          % (np.median(ms), np.percentile(ms, 90), len(ms)))


if __name__ == "__main__":
    main()
