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


def camera_model(K_row_major, D):
    """K (3, 3) and D from camera_info's K (9 values) and D; ImageError when unusable."""
    K = np.asarray(K_row_major, dtype=float).reshape(-1)
    D = np.asarray(D, dtype=float).reshape(-1)
    if K.size != 9 or not np.all(np.isfinite(K)) or not np.all(np.isfinite(D)):
        raise ImageError("camera_info K must hold 9 finite numbers and D finite numbers")
    K = K.reshape(3, 3)
    if K[0, 0] <= 0.0 or K[1, 1] <= 0.0:
        raise ImageError("camera_info K has no focal length (fx=%g, fy=%g)" % (K[0, 0], K[1, 1]))
    if D.size not in (0, 4, 5, 8, 12, 14):
        raise ImageError("camera_info D has %d coefficients" % D.size)
    return K, (D if D.size else np.zeros(5))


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
