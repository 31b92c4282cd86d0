"""The station's tag as a picture: one implementation for the printable tag (``make_tag``) and
the simulation's texture, so the simulated and the printed station carry the same marker.

The tag's edge length [m] (ar_track_alvar's ``marker_size``, in [cm] there) is the side of the
outer black square; a white quiet zone of ``margin_cells`` cells surrounds it so the detector
finds the square's edge against any background.
"""
import struct
import zlib

import cv2
import numpy as np

DEFAULT_DICTIONARY = "DICT_APRILTAG_36h11"
DEFAULT_ID = 0
DEFAULT_SIZE = 0.15  # [m] edge of the black square


def dictionary(name):
    """cv2.aruco dictionary by its OpenCV name, e.g. ``DICT_APRILTAG_36h11``."""
    if not name.startswith("DICT_") or not hasattr(cv2.aruco, name):
        raise ValueError("unknown cv2.aruco dictionary %r" % (name,))
    return cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, name))


def detector_parameters():
    """Fresh cv2.aruco detector parameters on either API: OpenCV < 4.7 (Debian 12's
    python3-opencv is 4.6) makes them with DetectorParameters_create (its constructor gives an
    object that crashes when used), 4.7 and later construct them."""
    create = getattr(cv2.aruco, "DetectorParameters_create", None)
    if create is None:
        return cv2.aruco.DetectorParameters()
    params = create()
    # OpenCV < 4.7 keeps only the bigger of two outlines this close (a share of the perimeter):
    # the white margin's, one cell outside the black square, and the tag is lost (4.7 and later
    # decode both). At 0.025 a 1-cell margin is far enough; the default is 0.05.
    params.minMarkerDistanceRate = 0.025
    return params


def marker_finder(name, params=None):
    """Function gray image -> (corners, ids, rejected) of cv2.aruco's marker detection in
    dictionary ``name``: cv2.aruco.ArucoDetector (OpenCV >= 4.7), else the older
    cv2.aruco.detectMarkers, with the same results."""
    d = dictionary(name)
    params = params if params is not None else detector_parameters()
    if hasattr(cv2.aruco, "ArucoDetector"):
        return cv2.aruco.ArucoDetector(d, params).detectMarkers
    return lambda gray: cv2.aruco.detectMarkers(gray, d, parameters=params)


def cells(name):
    """Cells across the black square (marker bits + the 1-cell black border)."""
    return dictionary(name).markerSize + 2


def tag_bitmap(name=DEFAULT_DICTIONARY, marker_id=DEFAULT_ID, cell_px=32, margin_cells=1):
    """uint8 image of the marker, ``cell_px`` pixels a cell, with a white margin of
    ``margin_cells`` cells on each side. Returns (image, pixels of the black square's side)."""
    d = dictionary(name)
    if not 0 <= marker_id < d.bytesList.shape[0]:
        raise ValueError("id %d not in %s (0..%d)" % (marker_id, name, d.bytesList.shape[0] - 1))
    side = cells(name) * cell_px
    draw = getattr(cv2.aruco, "generateImageMarker", None) or cv2.aruco.drawMarker  # < 4.7
    img = draw(d, marker_id, side, borderBits=1)
    m = margin_cells * cell_px
    return cv2.copyMakeBorder(img, m, m, m, m, cv2.BORDER_CONSTANT, value=255), side


def physical_size(size, name=DEFAULT_DICTIONARY, margin_cells=1):
    """Edge [m] of the whole picture (square plus margin) for a black square of ``size`` [m]."""
    n = cells(name)
    return size * (n + 2 * margin_cells) / n


def tag_corners(size):
    """Corners [m] of the black square in the tag frame (ar_track_alvar's convention: x right,
    y up, z out of the face, origin at the centre), in cv2.aruco's order TL, TR, BR, BL."""
    h = size / 2.0
    return np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])


# --- printable files (scripts/make_tag) -----------------------------------------------------
# Each file is exactly the picture: black square of ``size`` [m] plus the white margin, so it
# prints at physical size with "actual size" / 100 % scaling.

METRES_PER_INCH = 0.0254
POINTS_PER_METRE = 72.0 / METRES_PER_INCH   # PDF user space unit: 1/72 inch


def tag_cells(name=DEFAULT_DICTIONARY, marker_id=DEFAULT_ID, margin_cells=1):
    """Boolean grid of the picture, one entry per cell (True = black), margin included."""
    img, _ = tag_bitmap(name, marker_id, cell_px=1, margin_cells=margin_cells)
    return img < 128


def black_outlines(grid):
    """Closed outlines of the black cells of ``grid`` on the lattice of cell corners: a list of
    (N, 2) int arrays of (column, row) corners, row 0 at the top, each traced with black on its
    right-hand side as drawn on the picture (rows down), holes included, collinear corners
    dropped. Cells that touch only at a corner get separate outlines."""
    rows, cols = grid.shape
    black = np.zeros((rows + 2, cols + 2), bool)
    black[1:-1, 1:-1] = grid
    edges = {}  # start corner -> list of end corners; black on the right of start -> end
    for r in range(rows):
        for c in range(cols):
            if not grid[r, c]:
                continue
            R, C = r + 1, c + 1
            if not black[R - 1, C]:
                edges.setdefault((c, r), []).append((c + 1, r))          # top, left to right
            if not black[R, C + 1]:
                edges.setdefault((c + 1, r), []).append((c + 1, r + 1))  # right, downwards
            if not black[R + 1, C]:
                edges.setdefault((c + 1, r + 1), []).append((c, r + 1))  # bottom, right to left
            if not black[R, C - 1]:
                edges.setdefault((c, r + 1), []).append((c, r))          # left, upwards
    loops = []
    while edges:
        start = min(edges)
        loop, here, heading = [start], start, None
        while True:
            ends = edges[here]
            if len(ends) > 1 and heading is not None:
                # two ways on at a corner contact: turn right (keeps diagonal cells apart)
                right = (-heading[1], heading[0])
                nxt = min(ends, key=lambda e: 0 if (e[0] - here[0], e[1] - here[1]) == right else 1)
            else:
                nxt = ends[0]
            ends.remove(nxt)
            if not ends:
                del edges[here]
            heading, here = (nxt[0] - here[0], nxt[1] - here[1]), nxt
            if here == start:
                break
            loop.append(here)
        pts = np.array(loop)
        prev, nxt = np.roll(pts, 1, axis=0), np.roll(pts, -1, axis=0)
        turn = (pts[:, 0] - prev[:, 0]) * (nxt[:, 1] - pts[:, 1]) - \
            (pts[:, 1] - prev[:, 1]) * (nxt[:, 0] - pts[:, 0])
        loops.append(pts[turn != 0])
    return loops


def black_runs(grid):
    """(row, first column, length) of each horizontal run of black cells."""
    runs = []
    for r, row in enumerate(grid):
        c = 0
        while c < len(row):
            if row[c]:
                start = c
                while c < len(row) and row[c]:
                    c += 1
                runs.append((r, start, c - start))
            else:
                c += 1
    return runs


def png_bytes(name=DEFAULT_DICTIONARY, marker_id=DEFAULT_ID, size=DEFAULT_SIZE, margin_cells=1,
              dpi=600.0):
    """PNG of the picture at about ``dpi`` with a pHYs chunk (pixels per metre) that makes
    it print at ``physical_size(size)``: whole pixels per cell, the density set to match."""
    cell = size / cells(name)                                       # [m]
    cell_px = max(1, int(round(cell / METRES_PER_INCH * dpi)))
    img, _ = tag_bitmap(name, marker_id, cell_px=cell_px, margin_cells=margin_cells)
    ok, buf = cv2.imencode(".png", img)
    if not ok:
        raise ValueError("PNG encoding failed")
    data = buf.tobytes()
    ppm = int(round(cell_px / cell))                                # [px/m]
    body = b"pHYs" + struct.pack(">IIB", ppm, ppm, 1)               # unit 1: metre
    chunk = struct.pack(">I", 9) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)
    end_of_ihdr = 8 + 8 + 13 + 4                                    # signature + IHDR chunk
    return data[:end_of_ihdr] + chunk + data[end_of_ihdr:]


def svg_text(name=DEFAULT_DICTIONARY, marker_id=DEFAULT_ID, size=DEFAULT_SIZE, margin_cells=1):
    """SVG of the picture in millimetres (width/height in mm, one user unit = 1 mm)."""
    grid = tag_cells(name, marker_id, margin_cells)
    cell = size * 1e3 / cells(name)                                 # [mm]
    total = grid.shape[0] * cell                                    # [mm]
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           '<svg xmlns="http://www.w3.org/2000/svg" width="%.4fmm" height="%.4fmm" '
           'viewBox="0 0 %.4f %.4f" shape-rendering="crispEdges">' % (total, total, total, total),
           '<title>%s id %d, black square %.1f mm</title>' % (name, marker_id, size * 1e3),
           '<rect x="0" y="0" width="%.4f" height="%.4f" fill="#ffffff"/>' % (total, total)]
    out += ['<rect x="%.4f" y="%.4f" width="%.4f" height="%.4f" fill="#000000"/>'
            % (c * cell, r * cell, n * cell, cell) for r, c, n in black_runs(grid)]
    out.append("</svg>")
    return "\n".join(out) + "\n"


def pdf_bytes(name=DEFAULT_DICTIONARY, marker_id=DEFAULT_ID, size=DEFAULT_SIZE, margin_cells=1):
    """One-page PDF whose page is the picture, sizes in points (1/72 inch)."""
    grid = tag_cells(name, marker_id, margin_cells)
    n = grid.shape[0]
    cell = size * POINTS_PER_METRE / cells(name)                    # [pt]
    total = n * cell                                                # [pt]
    # PDF's y axis points up: grid row r spans y = (n - 1 - r) .. (n - r) cells
    rects = ["%.4f %.4f %.4f %.4f re" % (c * cell, (n - 1 - r) * cell, k * cell, cell)
             for r, c, k in black_runs(grid)]
    stream = ("0 g\n" + "\n".join(rects) + "\nf\n").encode("ascii")
    objects = [
        b"<< /Type /Catalog /Pages 2 0 R >>",
        b"<< /Type /Pages /Kids [3 0 R] /Count 1 >>",
        ("<< /Type /Page /Parent 2 0 R /MediaBox [0 0 %.4f %.4f] /Resources << >> "
         "/Contents 4 0 R >>" % (total, total)).encode("ascii"),
        b"<< /Length %d >>\nstream\n" % len(stream) + stream + b"endstream",
        ("<< /Title (%s id %d, black square %.1f mm) /Creator (autocharge make_tag) >>"
         % (name, marker_id, size * 1e3)).encode("ascii")]
    out = bytearray(b"%PDF-1.4\n")
    offsets = []
    for i, body in enumerate(objects, 1):
        offsets.append(len(out))
        out += b"%d 0 obj\n" % i + body + b"\nendobj\n"
    xref = len(out)
    out += b"xref\n0 %d\n0000000000 65535 f \n" % (len(objects) + 1)
    out += b"".join(b"%010d 00000 n \n" % o for o in offsets)
    out += (b"trailer\n<< /Size %d /Root 1 0 R /Info 5 0 R >>\nstartxref\n%d\n%%%%EOF\n"
            % (len(objects) + 1, xref))
    return bytes(out)


def write_printable(out, name=DEFAULT_DICTIONARY, marker_id=DEFAULT_ID, size=DEFAULT_SIZE,
                    margin_cells=1, dpi=600.0):
    """Write ``out``.png, ``out``.svg and ``out``.pdf of the tag; returns their paths."""
    paths = [out + ext for ext in (".png", ".svg", ".pdf")]
    # make all three first: a bad argument leaves no half-written files
    contents = [png_bytes(name, marker_id, size, margin_cells, dpi),
                svg_text(name, marker_id, size, margin_cells).encode("utf-8"),
                pdf_bytes(name, marker_id, size, margin_cells)]
    for path, data in zip(paths, contents):
        with open(path, "wb") as f:
            f.write(data)
    return paths
