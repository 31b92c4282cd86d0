"""The station's tag as a textured OBJ quad (OBJ + MTL + PNG) for pybullet and rviz.

pybullet maps only one cell of a texture atlas onto each face of a box, so the tag is a quad of
two triangles whose UVs span the whole picture. The quad lies in the tag frame (ar_track_alvar's
convention: x right, y up, z out of the face, origin at the centre) with its normal +z, so seen
from outside the face it shows the picture as printed (not mirrored). Its edge is the whole
picture, black square plus white margin: ``autocharge.perception.tag_image.physical_size(size)``.
"""
import os

import cv2

from autocharge.perception import tag_image

# OBJ vertex order: bottom-left, bottom-right, top-right, top-left (as seen from +z);
# OBJ texture v runs upwards, so the PNG's top row (v = 1) is at the quad's top edge (+y).
_CORNERS = ((-1, -1), (1, -1), (1, 1), (-1, 1))


def mesh_name(dictionary=tag_image.DEFAULT_DICTIONARY, marker_id=tag_image.DEFAULT_ID,
              size=tag_image.DEFAULT_SIZE):
    """Base file name of the mesh: the default tag is ``tag``, others name id and size [mm].

    Distinct pictures get distinct PNG names: pybullet caches textures by file name.
    """
    if (dictionary, marker_id, size) == (tag_image.DEFAULT_DICTIONARY, tag_image.DEFAULT_ID,
                                         tag_image.DEFAULT_SIZE):
        return "tag"
    return "tag_%s_%d_%.1fmm" % (dictionary.replace("DICT_", "").lower(), marker_id, size * 1e3)


def write_tag_mesh(out_dir, dictionary=tag_image.DEFAULT_DICTIONARY,
                   marker_id=tag_image.DEFAULT_ID, size=tag_image.DEFAULT_SIZE, cell_px=32):
    """Write ``<name>.obj``, ``<name>.mtl`` and ``<name>.png`` into ``out_dir``.

    size [m] is the edge of the black square; cell_px [px] the texture's pixels per tag cell.
    Returns the OBJ's path. The files are deterministic: rewriting gives identical bytes.
    """
    os.makedirs(out_dir, exist_ok=True)
    name = mesh_name(dictionary, marker_id, size)
    img, _ = tag_image.tag_bitmap(dictionary, marker_id, cell_px=cell_px)
    half = tag_image.physical_size(size, dictionary) / 2.0  # [m]
    lines = ["# %s id %d, black square %.4f m, whole picture %.4f m; tag frame: x right, "
             "y up, z out of the face" % (dictionary, marker_id, size, 2 * half),
             "mtllib %s.mtl" % name, "o tag"]
    lines += ["v %.6f %.6f 0.000000" % (sx * half, sy * half) for sx, sy in _CORNERS]
    lines += ["vt %d %d" % ((sx + 1) // 2, (sy + 1) // 2) for sx, sy in _CORNERS]
    lines += ["vn 0 0 1", "usemtl tag", "s off", "f 1/1/1 2/2/1 3/3/1", "f 1/1/1 3/3/1 4/4/1"]
    obj = os.path.join(out_dir, name + ".obj")
    with open(obj, "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(out_dir, name + ".mtl"), "w") as f:
        f.write("newmtl tag\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nd 1\nillum 1\nmap_Kd %s.png\n" % name)
    # grey image -> PNG is byte-stable across runs (no timestamp chunk in cv2's writer)
    cv2.imwrite(os.path.join(out_dir, name + ".png"), img)
    return obj
