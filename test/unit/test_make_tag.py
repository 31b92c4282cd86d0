"""scripts/make_tag: the printable tag has the right physical size and is the right tag.

The SVG and PDF are read back (their rectangles drawn into a cell grid) and the PNG decoded, and
each picture is run through the detector: the id found must be the one asked for.
"""
import os
import re
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET

import cv2
import numpy as np
import pytest

from autocharge.perception import tag_image
from autocharge.perception.detector import TagDetector, DetectorConfig

SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "make_tag")
SIZE = 0.12                   # [m] black square asked for
MARGIN = 2                    # [cells]
MARKER_ID = 17
SQUARE_CELLS = 8              # 36h11: 6 x 6 bits and a 1-cell black border
CELLS = SQUARE_CELLS + 2 * MARGIN
PAGE = SIZE * CELLS / SQUARE_CELLS   # [m] whole picture: 0.18 m
LENGTH_TOL = 1e-5             # [m] 0.01 mm, rounding of the printed numbers
MM_PER_M = 1e3
PT_PER_M = 72.0 / 0.0254
K = np.array([[500.0, 0, 320], [0, 500.0, 240], [0, 0, 1]])   # [px] any camera: only the id counts


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("tag") / "station")
    subprocess.run([sys.executable, SCRIPT, "--id", str(MARKER_ID), "--size", str(SIZE),
                    "--margin", str(MARGIN), "--dpi", "150", "--out", out],
                   check=True, capture_output=True)
    return out


def detected_ids(grid_or_image, cell_px=16):
    """Ids the detector finds in a picture (a boolean cell grid or a uint8 image)."""
    img = grid_or_image
    if img.dtype == bool:
        img = np.where(img, 0, 255).astype(np.uint8)
        img = cv2.resize(img, None, fx=cell_px, fy=cell_px, interpolation=cv2.INTER_NEAREST)
    img = cv2.copyMakeBorder(img, 40, 40, 40, 40, cv2.BORDER_CONSTANT, value=128)
    return [d.id for d in TagDetector(DetectorConfig(marker_size=SIZE)).detect(img, K)]


def test_png_prints_at_the_physical_size(files):
    data = open(files + ".png", "rb").read()
    width, height = struct.unpack(">II", data[16:24])
    i = data.index(b"pHYs")
    ppx, ppy, unit = struct.unpack(">IIB", data[i + 4:i + 13])
    assert unit == 1                                     # pixels per metre
    assert width == height and ppx == ppy
    assert width / ppx == pytest.approx(PAGE, abs=LENGTH_TOL * 10)   # one pixel of rounding
    assert 140 < ppx * 0.0254 < 160                                  # about the 150 dpi asked for
    assert width % CELLS == 0                                        # whole pixels per cell


def test_png_is_the_tag(files):
    img = cv2.imread(files + ".png", cv2.IMREAD_GRAYSCALE)
    assert detected_ids(img) == [MARKER_ID]
    # and the same picture as the simulation's texture, cell for cell
    cell = img.shape[0] // CELLS
    cells = img[cell // 2::cell, cell // 2::cell] < 128
    assert np.array_equal(cells, tag_image.tag_cells(marker_id=MARKER_ID, margin_cells=MARGIN))


def test_svg_is_in_millimetres_and_the_tag(files):
    root = ET.parse(files + ".svg").getroot()
    ns = "{http://www.w3.org/2000/svg}"
    assert root.get("width") == root.get("height")
    assert root.get("width").endswith("mm")
    assert float(root.get("width")[:-2]) == pytest.approx(PAGE * MM_PER_M,
                                                          abs=LENGTH_TOL * MM_PER_M)
    assert [float(v) for v in root.get("viewBox").split()] == pytest.approx(
        [0, 0, PAGE * MM_PER_M, PAGE * MM_PER_M], abs=LENGTH_TOL * MM_PER_M)
    black = [r for r in root.iter(ns + "rect") if r.get("fill") == "#000000"]
    x0 = min(float(r.get("x")) for r in black)
    x1 = max(float(r.get("x")) + float(r.get("width")) for r in black)
    y0 = min(float(r.get("y")) for r in black)
    y1 = max(float(r.get("y")) + float(r.get("height")) for r in black)
    cell = SIZE * MM_PER_M / SQUARE_CELLS                          # [mm]
    assert (x0, y0) == pytest.approx((MARGIN * cell, MARGIN * cell), abs=LENGTH_TOL * MM_PER_M)
    assert x1 - x0 == pytest.approx(SIZE * MM_PER_M, abs=LENGTH_TOL * MM_PER_M)   # the square
    assert y1 - y0 == pytest.approx(SIZE * MM_PER_M, abs=LENGTH_TOL * MM_PER_M)
    grid = np.zeros((CELLS, CELLS), bool)                          # SVG: y down, rows top first
    for r in black:
        row, col = round(float(r.get("y")) / cell), round(float(r.get("x")) / cell)
        grid[row, col:col + round(float(r.get("width")) / cell)] = True
    assert detected_ids(grid) == [MARKER_ID]


def test_pdf_page_is_the_physical_size_and_the_tag(files):
    data = open(files + ".pdf", "rb").read()
    assert data.startswith(b"%PDF-1.4") and data.rstrip().endswith(b"%%EOF")
    # the cross-reference table points at each object
    xref = int(re.search(rb"startxref\n(\d+)", data).group(1))
    assert data[xref:xref + 4] == b"xref"
    offsets = [int(o) for o in re.findall(rb"(\d{10}) 00000 n ", data)]
    for i, off in enumerate(offsets, 1):
        assert data[off:].startswith(b"%d 0 obj" % i)
    box = [float(v) for v in re.search(rb"/MediaBox \[([\d. ]+)\]", data).group(1).split()]
    assert box == pytest.approx([0, 0, PAGE * PT_PER_M, PAGE * PT_PER_M], abs=LENGTH_TOL * PT_PER_M)
    rects = [[float(v) for v in m.split()] for m in re.findall(rb"([\d. ]+) re", data)]
    x0 = min(r[0] for r in rects)
    x1 = max(r[0] + r[2] for r in rects)
    assert x0 == pytest.approx(MARGIN * SIZE / SQUARE_CELLS * PT_PER_M, abs=LENGTH_TOL * PT_PER_M)
    assert x1 - x0 == pytest.approx(SIZE * PT_PER_M, abs=LENGTH_TOL * PT_PER_M)
    cell = SIZE / SQUARE_CELLS * PT_PER_M                          # [pt]
    grid = np.zeros((CELLS, CELLS), bool)                          # PDF: y up, so flip the rows
    for x, y, w, _ in rects:
        row = CELLS - 1 - round(y / cell)
        grid[row, round(x / cell):round(x / cell) + round(w / cell)] = True
    assert detected_ids(grid) == [MARKER_ID]


def test_bad_arguments_fail_with_a_message(tmp_path):
    for args in (["--id", "100000"], ["--dictionary", "DICT_NONE"], ["--size", "-1"]):
        r = subprocess.run([sys.executable, SCRIPT, "--out", str(tmp_path / "x")] + args,
                           capture_output=True, text=True)
        assert r.returncode != 0
        assert r.stderr.strip()
    assert not list(tmp_path.iterdir())
