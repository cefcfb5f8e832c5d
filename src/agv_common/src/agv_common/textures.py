"""Bitmaps of the device markers and the diamond landmarks, and where they sit on their face.

The simulator warps exactly these images onto the faces; the vision package's object points
follow from the same layout. A texture of ``side_px`` pixels covers a square of ``side_m``
metres centred on its face frame: pixel column u (0 = left) and row v (0 = top) map to
x = (u - side_px/2) * side_m/side_px, y = (side_px/2 - v) * side_m/side_px (image top is up).
"""
import cv2
import numpy as np


def dictionary(name):
    """The OpenCV ArUco dictionary called ``name`` (e.g. 'DICT_5X5_1000')."""
    if not hasattr(cv2.aruco, name):
        raise ValueError("unknown ArUco dictionary '%s'" % name)
    return cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, name))


def marker_texture(aruco_dict, marker_id, px_per_module=8, quiet_modules=1):
    """A marker with a white quiet zone. Returns (image uint8, side_m_per_marker_m).

    The marker (black border included) spans ``marker_bits + 2`` modules; the quiet zone adds
    ``quiet_modules`` white modules on each side. The second value is the texture's side as a
    multiple of the marker's side, to size the textured square on the face.
    """
    modules = aruco_dict.markerSize + 2
    marker = cv2.aruco.generateImageMarker(aruco_dict, int(marker_id), modules * px_per_module, borderBits=1)
    pad = quiet_modules * px_per_module
    image = cv2.copyMakeBorder(marker, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=255)
    return image, (modules + 2.0 * quiet_modules) / modules


def diamond_texture(aruco_dict, marker_ids, square_length_m, marker_length_m, px_per_square=120,
                    quiet_squares=0.25):
    """A 3x3 ChArUco diamond with ``marker_ids`` in OpenCV's order and a white margin.

    Returns (image uint8, side_m): the full texture covers ``side_m`` metres. OpenCV's diamond
    detector reports the ids in the given order and the four inner corners as the texture's
    top-left, top-right, bottom-right, bottom-left (agv_common.device.diamond_inner_corners_local).
    """
    board = cv2.aruco.CharucoBoard((3, 3), square_length_m, marker_length_m, aruco_dict,
                                   np.asarray(marker_ids, dtype=np.int32))
    side = 3 * px_per_square
    image = board.generateImage((side, side), marginSize=0, borderBits=1)
    pad = int(round(quiet_squares * px_per_square))
    image = cv2.copyMakeBorder(image, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=255)
    return image, square_length_m * (3.0 + 2.0 * pad / px_per_square)


def texture_corners_local(side_m):
    """3D corners (4, 3) of a square texture of ``side_m`` on its face: TL, TR, BR, BL."""
    h = side_m / 2.0
    return np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])
