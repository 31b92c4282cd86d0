"""Sub-pixel corners of a tag's black square from line fits of its four edges (the detector's
default ``corner_refinement``, see autocharge.perception.detector), and the lens model's
undistortion of image points.

Image points are (u, v) [px]; ``K`` is the 3x3 pinhole matrix, ``D`` OpenCV's distortion
coefficients (plumb_bob: k1, k2, p1, p2, k3).
"""
import math
from typing import List, NamedTuple

import cv2
import numpy as np


def undistort(points, K, D):
    """Image points (N x 2) [px] as the ideal pinhole K would see them (unchanged if D is 0)."""
    if not D.any():
        return points
    return cv2.undistortPoints(points.reshape(-1, 1, 2), K, D, P=K).reshape(-1, 2)


def distort(points, K, D):
    """Inverse of undistort: ideal pinhole points (N x 2) [px] into the distorted image."""
    if not D.any():
        return points
    rays = np.column_stack([points, np.ones(len(points))]) @ np.linalg.inv(K).T
    return cv2.projectPoints(rays, np.zeros(3), np.zeros(3), K, D)[0].reshape(-1, 2)


def _line_fits(starts, labels, major, minor, weights):
    """Least-squares minor = a + b major over each run of points (run i starts at starts[i];
    ``labels`` gives each point's run; weights 0/1). Returns (a, b, residual variance [px^2],
    count); count < 3 marks a line that could not be fitted."""
    wm = weights * major
    n, sr, srr, sx, srx = np.add.reduceat(
        np.stack([weights, wm, wm * major, weights * minor, wm * minor]), starts, axis=1)
    det = n * srr - sr * sr
    good = (n >= 3) & (det > 1e-9)
    b = np.where(good, n * srx - sr * sx, 0.0) / np.where(good, det, 1.0)
    a = np.where(good, sx - b * sr, 0.0) / np.maximum(n, 1.0)
    resid = minor - a[labels] - b[labels] * major
    var = np.add.reduceat(weights * resid * resid, starts) / np.maximum(n - 2.0, 1.0)
    return a, b, var, np.where(good, n, 0.0)


class _Edges(NamedTuple):
    """The pixel rows (or columns) crossing the four edges, all edges' rows in one array."""
    vertical: List[bool]      # per edge: steeper than 45 deg (pixel rows cross it)
    counts: List[int]         # per edge: rows crossing it
    labels: np.ndarray        # per row: its edge
    starts: np.ndarray        # per edge: index of its first row
    major: np.ndarray         # per row: its coordinate along the edge [px]
    stride_minor: np.ndarray  # per row: flat-index step across the edge
    limit: np.ndarray         # per row: image size across the edge [px]
    sign: np.ndarray          # per row: +1 when the square's inside lies towards larger minor
    inside_rows: np.ndarray   # per row: within the image
    base_major: np.ndarray    # per row: flat index of the row's start
    a: np.ndarray             # per edge: line minor = a + b major through the rough corners
    b: np.ndarray


def _edge_rows(pts, shape, m, max_rows):
    """The rows crossing each edge of the rough corners ``pts`` (TL, TR, BR, BL) of an image
    of ``shape`` (h, w), away from the corners by m + 2 px; None when an edge is too short."""
    h, w = shape
    cx, cy = sum(p[0] for p in pts) / 4.0, sum(p[1] for p in pts) / 4.0
    # per edge, in its (major, minor) axes: major the image axis it runs along (v for a
    # steep edge, whose rows cross it), minor the other; the flat pixel index is
    # major * stride_major + minor * stride_minor
    vertical, lines0, rows, per_edge = [], [], [], []
    for i in range(4):
        (x0, y0), (x1, y1) = pts[i], pts[i - 3]
        vert = abs(y1 - y0) >= abs(x1 - x0)
        a0, b0, a1, b1 = (y0, x0, y1, x1) if vert else (x0, y0, x1, y1)
        slope = (b1 - b0) / (a1 - a0)
        c_major, c_minor = (cy, cx) if vert else (cx, cy)
        inside = 1.0 if c_minor > b0 + (c_major - a0) * slope else -1.0   # towards the centre
        lo, hi = math.ceil(min(a0, a1) + m + 2), math.floor(max(a0, a1) - m - 2)
        if hi - lo < 2:
            return None
        n = int(min(hi - lo + 1, max_rows))    # evenly spread, whole pixels apart
        rows.append(lo + np.rint(np.arange(n) * ((hi - lo) / (n - 1.0))))
        vertical.append(vert)
        lines0.append((b0 - a0 * slope, slope))
        per_edge.append((w if vert else 1, 1 if vert else w, h if vert else w,
                         w if vert else h, inside))
    counts = [len(r) for r in rows]
    major = np.concatenate(rows)
    stride_major, stride_minor, major_end, limit, sign = (
        np.repeat(np.array(col, dtype=float if j == 4 else np.intp), counts)
        for j, col in enumerate(zip(*per_edge)))
    a, b = (np.array(col) for col in zip(*lines0))
    return _Edges(vertical, counts, np.repeat(np.arange(4), counts), np.cumsum(counts) - counts,
                  major, stride_minor, limit, sign[:, None], (major >= 0) & (major < major_end),
                  np.clip(major, 0, major_end - 1).astype(np.intp) * stride_major, a, b)


def _fit_edges(gray, e, m, iterations):
    """Edge points across each row and the lines through them, re-centred ``iterations``
    times: (a, b, var, n, pos, keep) of the last fit, or None when a line has < 3 points."""
    labels, starts, major = e.labels, e.starts, e.major
    minor = e.a[labels] + e.b[labels] * major
    pixels = gray.ravel()
    for it in range(iterations + 1):
        # the first pass, around the rough corners, looks one pixel further to each side
        half = m + 1 if it == 0 else m
        offsets = np.arange(-half, half + 1)
        mids = offsets[:-1] + 0.5                        # between neighbouring pixels
        window = offsets * e.stride_minor[:, None]
        base = np.rint(minor).astype(np.intp)
        valid = e.inside_rows & (base >= half) & (base < e.limit - half)
        base[~valid] = half
        vals = pixels.take((e.base_major + base * e.stride_minor)[:, None] + window)
        g = np.diff(vals.astype(np.float32), axis=1) * e.sign
        np.minimum(g, 0.0, out=g)                   # steps towards the dark inside are < 0
        step = g.sum(axis=1)
        pos = base + (g @ mids) / np.minimum(step, -1e-6)
        # a row whose step is weak crosses no clean edge (a corner, occlusion, the image edge)
        mean_step = (np.add.reduceat(step * valid, starts)
                     / np.maximum(np.add.reduceat(valid.astype(float), starts), 1.0))
        keep = (valid & (step < 0.5 * mean_step[labels])).astype(np.float64)
        a, b, var, n = _line_fits(starts, labels, major, pos, keep)
        if n.min() < 3:
            return None
        minor = a[labels] + b[labels] * major
    return a, b, var, n, pos, keep


def _intersect(vertical, a, b):
    """Corners (4 x 2) [px] where adjacent edge lines minor = a + b major meet, or None when
    two are parallel."""
    # lines (lu, lv, -a) . (u, v, 1) = 0 from minor = a + b major; corner i = edges i - 1, i
    coef = [(1.0, -bi, -ai) if vert else (-bi, 1.0, -ai)
            for vert, ai, bi in zip(vertical, a.tolist(), b.tolist())]
    out = []
    for i in range(4):
        (pu, pv, pc), (lu, lv, lc) = coef[i - 1], coef[i]
        den = pu * lv - pv * lu
        if abs(den) < 1e-12:
            return None
        out.append(((pv * lc - pc * lv) / den, (pc * lu - pu * lc) / den))
    return np.array(out)


def edge_line_corners(gray, corners, K=None, D=None, cells=8, iterations=1, max_rows=40):
    """Corners (4 x 2) [px] of the black square re-estimated from its edges, and their noise
    [px] (per coordinate), or None when an edge cannot be fitted.

    ``corners`` (TL, TR, BR, BL, e.g. cv2.aruco's, within about a pixel) give each edge's rough
    place. Along an edge, every pixel row (an edge steeper than 45 deg) or column crosses it
    (at most ``max_rows`` of them, evenly spread); across a window of 2m + 1 pixels there, the
    differences of neighbouring pixels stepping down into the dark square (steps the other
    way, from the inner cells or the margin's outer edge, count 0) weigh the half-pixel
    positions between them: their weighted mean is where the intensity step sits. For an edge
    of any blur that is symmetric across it, and for the box-filtered step of a camera pixel,
    that is the edge itself. Rows within m + 2 px of a corner are left out (the other edge and
    the corner's rounding). A line is fitted through these points, the windows re-centred on
    it ``iterations`` times (the first pass, around the rough corners, one pixel wider), and
    adjacent lines intersected. With lens distortion (``K``, ``D``) the points are undistorted
    before the final fit and the corners distorted back. The window m is 1..3 px, less than
    half a cell (``cells`` across the square), so it holds one edge.
    """
    c = np.asarray(corners, dtype=np.float64).reshape(4, 2)
    pts = c.tolist()
    sides = [math.hypot(pts[i - 3][0] - pts[i][0], pts[i - 3][1] - pts[i][1]) for i in range(4)]
    m = int(min(3, max(1, math.floor(0.125 * sum(sides) / cells))))
    if min(sides) < 4.0:
        return None
    edges = _edge_rows(pts, gray.shape, m, max_rows)
    fit = None if edges is None else _fit_edges(gray, edges, m, iterations)
    if fit is None:
        return None
    a, b, var, n, pos, keep = fit
    if K is not None and D is not None and np.any(D):
        vert = np.repeat(edges.vertical, edges.counts)
        major = edges.major
        image_pts = np.where(vert[:, None], np.column_stack([pos, major]),
                             np.column_stack([major, pos]))
        und = undistort(image_pts, K, D)
        und_major = np.where(vert, und[:, 1], und[:, 0])
        und_minor = np.where(vert, und[:, 0], und[:, 1])
        a, b, var, n = _line_fits(edges.starts, edges.labels, und_major, und_minor, keep)
        if n.min() < 3:
            return None
    out = _intersect(edges.vertical, a, b)
    if out is None:
        return None
    if K is not None and D is not None:
        out = distort(out, K, D)
    if not np.all(np.isfinite(out)) or np.max(np.abs(out - c)) > 3.0:
        return None
    # a fitted line's end is known to 2 sigma / sqrt(n) of its points' scatter
    sigma = float(np.sqrt(np.mean(4.0 * var / n)))
    return out, sigma
