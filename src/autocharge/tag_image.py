"""The station's tag as a picture: one implementation for the printable tag (``make_tag``) and
the simulation's texture, so the simulated and the printed station carry the same marker.

The tag's edge length [m] (ar_track_alvar's ``marker_size``, in [cm] there) is the side of the
outer black square; a white quiet zone of ``margin_cells`` cells surrounds it so the detector
finds the square's edge against any background.
"""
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
    img = cv2.aruco.generateImageMarker(d, marker_id, side, borderBits=1)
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
