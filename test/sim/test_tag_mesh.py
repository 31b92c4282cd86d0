"""The tag's OBJ/MTL/PNG: urdf/meshes holds exactly what the generator writes, at the right size."""
import os

import cv2
import numpy as np
import pytest

from autocharge.perception import tag_image
from autocharge.sim.tag_mesh import mesh_name, write_tag_mesh
from sim_helpers import URDF_DIR

MESH_DIR = os.path.join(URDF_DIR, "meshes")


def test_committed_mesh_is_the_generated_default(tmp_path):
    obj = write_tag_mesh(str(tmp_path))
    assert os.path.basename(obj) == "tag.obj"
    for ext in ("obj", "mtl"):
        with open(os.path.join(MESH_DIR, "tag." + ext)) as a:
            committed = a.read()
        with open(str(tmp_path / ("tag." + ext))) as b:
            assert committed == b.read(), "urdf/meshes/tag.%s is stale: re-run write_tag_mesh" % ext
    committed = cv2.imread(os.path.join(MESH_DIR, "tag.png"), cv2.IMREAD_UNCHANGED)
    fresh = cv2.imread(str(tmp_path / "tag.png"), cv2.IMREAD_UNCHANGED)
    assert committed is not None and np.array_equal(committed, fresh)


def test_quad_spans_the_whole_picture(tmp_path):
    size = 0.1  # [m] black square; picture 0.1 * 10 / 8 = 0.125 m
    obj = write_tag_mesh(str(tmp_path), marker_id=3, size=size)
    with open(obj) as f:
        vertices = np.array([[float(v) for v in line.split()[1:]]
                             for line in f if line.startswith("v ")])
    assert vertices.shape == (4, 3)
    assert np.ptp(vertices[:, 0]) == pytest.approx(0.125, abs=1e-6)
    assert np.ptp(vertices[:, 1]) == pytest.approx(0.125, abs=1e-6)
    assert np.all(vertices[:, 2] == 0.0)
    img = cv2.imread(obj[:-3] + "png", cv2.IMREAD_GRAYSCALE)
    d = tag_image.dictionary(tag_image.DEFAULT_DICTIONARY)
    _, ids, _ = cv2.aruco.ArucoDetector(d).detectMarkers(img)
    assert ids is not None and list(np.asarray(ids).ravel()) == [3]


def test_distinct_tags_get_distinct_file_names():
    # pybullet caches textures by file name
    names = {mesh_name(), mesh_name(marker_id=1), mesh_name(size=0.16),
             mesh_name("DICT_4X4_50", 0, 0.15)}
    assert len(names) == 4 and mesh_name() == "tag"
