"""sensor_msgs/Image fields <-> numpy without cv_bridge (Debian's cv_bridge links another OpenCV).

Plain values in and out (no message types): ``decode`` takes encoding, height, width, step and the
data bytes; ``encode_bgr`` returns the fields of a ``bgr8`` image.
"""
import cv2
import numpy as np

CHANNELS = {"mono8": 1, "8UC1": 1, "bgr8": 3, "rgb8": 3}


class ImageError(ValueError):
    """An image message that cannot be used; the message says why."""


def decode_gray(encoding, height, width, step, data):
    """A grey uint8 (H, W) image from the fields of a mono8, bgr8 or rgb8 sensor_msgs/Image."""
    if encoding not in CHANNELS:
        raise ImageError("unsupported encoding '%s' (supported: %s)" % (encoding, ", ".join(sorted(CHANNELS))))
    channels = CHANNELS[encoding]
    if height <= 0 or width <= 0 or step < width * channels:
        raise ImageError("bad image size %dx%d, step %d for %s" % (width, height, step, encoding))
    if len(data) != height * step:
        raise ImageError("image data has %d bytes, expected height*step = %d" % (len(data), height * step))
    rows = np.frombuffer(bytes(data), dtype=np.uint8).reshape(height, step)[:, :width * channels]
    if channels == 1:
        return np.ascontiguousarray(rows)
    image = rows.reshape(height, width, 3)
    return cv2.cvtColor(image, cv2.COLOR_BGR2GRAY if encoding == "bgr8" else cv2.COLOR_RGB2GRAY)


def encode_bgr(image):
    """(encoding, height, width, step, data bytes) of a bgr8 image from a grey or BGR array."""
    if image.ndim == 2:
        image = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
    image = np.ascontiguousarray(image, dtype=np.uint8)
    h, w = image.shape[:2]
    return "bgr8", h, w, 3 * w, image.tobytes()


# distortion models of sensor_msgs/CameraInfo and the number of D coefficients each takes
PINHOLE_MODELS = {"plumb_bob": (0, 5), "rational_polynomial": (8,)}
EQUIDISTANT = "equidistant"


def camera_model(K_row_major, D, distortion_model="plumb_bob"):
    """K (3, 3) and D (OpenCV's pinhole model) from camera_info's K (9 values), D and distortion_model.

    ``plumb_bob`` (k1 k2 p1 p2 k3) and ``rational_polynomial`` (k1 k2 p1 p2 k3 k4 k5 k6) are OpenCV's
    pinhole model as they are; an empty model is accepted only with no or all-zero D. ``equidistant``
    is not a pinhole model (use ``camera_from_info``); anything else is refused. ImageError says why.
    """
    K = np.asarray(K_row_major, dtype=float).reshape(-1)
    D = np.asarray(D, dtype=float).reshape(-1)
    if K.size != 9 or not np.all(np.isfinite(K)) or not np.all(np.isfinite(D)):
        raise ImageError("camera_info K must hold 9 finite numbers and D finite numbers")
    K = K.reshape(3, 3)
    if K[0, 0] <= 0.0 or K[1, 1] <= 0.0:
        raise ImageError("camera_info K has no focal length (fx=%g, fy=%g)" % (K[0, 0], K[1, 1]))
    if distortion_model == "" and not np.any(D):
        return K, np.zeros(5)
    if distortion_model not in PINHOLE_MODELS:
        raise ImageError("camera_info distortion_model '%s' is not supported (supported: %s, %s)"
                         % (distortion_model, ", ".join(sorted(PINHOLE_MODELS)), EQUIDISTANT))
    if D.size not in PINHOLE_MODELS[distortion_model]:
        raise ImageError("camera_info D has %d coefficients; %s takes %s" % (
            D.size, distortion_model, " or ".join(str(n) for n in PINHOLE_MODELS[distortion_model])))
    return K, (D if D.size else np.zeros(5))


class FisheyeRectifier:
    """Remaps an ``equidistant`` (OpenCV fisheye, D = k1..k4) image to the pinhole camera K without
    distortion (cv2.fisheye.initUndistortRectifyMap), so the pinhole pipeline sees a true pinhole image."""

    def __init__(self, K, D4, width, height):
        self.map1, self.map2 = cv2.fisheye.initUndistortRectifyMap(K, np.asarray(D4, dtype=float).reshape(4, 1),
                                                                   np.eye(3), K, (int(width), int(height)),
                                                                   cv2.CV_16SC2)

    def apply(self, gray):
        return cv2.remap(gray, self.map1, self.map2, cv2.INTER_LINEAR)


def camera_from_info(K_row_major, D, distortion_model, width, height):
    """(K, D, rectifier or None) for the pipeline: pinhole models as they are (``camera_model``);
    ``equidistant`` through OpenCV's fisheye model: the image is rectified to K, D = 0."""
    if distortion_model != EQUIDISTANT:
        return camera_model(K_row_major, D, distortion_model) + (None,)
    K, _ = camera_model(K_row_major, [], "plumb_bob")
    D = np.asarray(D, dtype=float).reshape(-1)
    if D.size != 4 or not np.all(np.isfinite(D)):
        raise ImageError("camera_info D has %d coefficients; equidistant takes 4 finite ones" % D.size)
    if not (width and height):
        raise ImageError("camera_info of an equidistant camera needs its width and height")
    return K, np.zeros(5), FisheyeRectifier(K, D, width, height)


def check_image_size(info_width, info_height, width, height):
    """ImageError when camera_info gives a size (non-zero) that differs from the image's."""
    if info_width and info_height and (info_width, info_height) != (width, height):
        raise ImageError("image is %dx%d but camera_info says %dx%d" % (width, height, info_width, info_height))


def draw_debug(gray, result):
    """BGR image with the markers, device centres and diamond corners of a FrameResult drawn."""
    image = cv2.cvtColor(gray, cv2.COLOR_GRAY2BGR)
    if result.marker_ids:
        corners = tuple(np.asarray(c, dtype=np.float32).reshape(1, 4, 2) for c in result.marker_corners)
        cv2.aruco.drawDetectedMarkers(image, corners, np.asarray(result.marker_ids, dtype=np.int32).reshape(-1, 1))
    for lm in result.landmarks:
        pts = np.round(np.asarray(lm.corners_px)).astype(np.int32).reshape(-1, 1, 2)
        cv2.polylines(image, [pts], True, (0, 0, 255), 2)
    for dev in result.devices:
        best = max(dev.faces, key=lambda f: f.pose.area_px)
        x, y = np.round(best.pose.corners_px.mean(axis=0)).astype(int)
        cv2.putText(image, "R%d %.2fm" % (dev.robot_id, dev.distance_m), (int(x), int(y)),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 200, 0), 1)
    return image
