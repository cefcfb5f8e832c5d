"""Printable marker sheets at exact scale (SVG, millimetres), from the same bitmaps the simulator
draws and the detector expects (agv_common.textures), so a lab prints exactly what it detects.

Every black run of a bitmap row is one vector rectangle (no resampling by the printer driver),
on a texel grid chosen so that every module and square edge falls on a texel edge. Each sheet
carries its IDs, sizes and a 100 mm ruler to check the printer's scale (print at 100 %).
"""
import math

from agv_common import device, textures

RULER_MM = 100.0


def _svg_rects(image, x0_mm, y0_mm, pitch_mm):
    """One <rect> per horizontal run of dark texels (< 128) of ``image``."""
    out = []
    dark = image < 128
    for row in range(dark.shape[0]):
        line = dark[row]
        col = 0
        n = len(line)
        while col < n:
            if not line[col]:
                col += 1
                continue
            start = col
            while col < n and line[col]:
                col += 1
            out.append('<rect x="%.4f" y="%.4f" width="%.4f" height="%.4f"/>' % (
                x0_mm + start * pitch_mm, y0_mm + row * pitch_mm, (col - start) * pitch_mm, pitch_mm))
    return out


def _ruler(x_mm, y_mm):
    parts = ['<g stroke="black" stroke-width="0.2" fill="none">',
             '<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f"/>' % (x_mm, y_mm, x_mm + RULER_MM, y_mm)]
    for k in range(int(RULER_MM) + 1):
        tick = 4.0 if k % 10 == 0 else (2.5 if k % 5 == 0 else 1.5)
        parts.append('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f"/>' % (x_mm + k, y_mm, x_mm + k, y_mm - tick))
    parts.append("</g>")
    parts.append(_text(x_mm, y_mm + 5.0, "this ruler is %d mm long: print at 100 %% (no fit to page)"
                       % RULER_MM, 3.0))
    return parts


def _text(x_mm, y_mm, text, size_mm=3.5):
    return '<text x="%.2f" y="%.2f" font-family="sans-serif" font-size="%.2f">%s</text>' % (x_mm, y_mm, size_mm, text)


def _svg(width_mm, height_mm, body):
    return "\n".join(['<?xml version="1.0" encoding="UTF-8"?>',
                      '<svg xmlns="http://www.w3.org/2000/svg" width="%.2fmm" height="%.2fmm" '
                      'viewBox="0 0 %.3f %.3f">' % (width_mm, height_mm, width_mm, height_mm),
                      '<rect x="0" y="0" width="%.3f" height="%.3f" fill="white"/>' % (width_mm, height_mm)]
                     + body + ["</svg>", ""])


def marker_svg_parts(dictionary, marker_id, marker_size_m, x_mm, y_mm):
    """A marker (black border included) of ``marker_size_m`` with its top-left at (x_mm, y_mm)."""
    image, _ = textures.marker_texture(dictionary, marker_id, px_per_module=1, quiet_modules=0)
    pitch = 1000.0 * marker_size_m / image.shape[0]
    return ['<g fill="black">'] + _svg_rects(image, x_mm, y_mm, pitch) + ["</g>"]


def device_sheet(robot_id, hardware, dictionary_name="DICT_5X5_1000", page_mm=(210.0, 297.0), margin_mm=15.0):
    """SVG of robot ``robot_id``'s ten device markers, each inside its face's cut outline."""
    dictionary = textures.dictionary(dictionary_name)
    body = [_text(margin_mm, margin_mm, "robot %d device markers (%s): cut along the gray outline (face size), "
                  "glue centred, upright" % (robot_id, dictionary_name), 4.0)]
    x, y, row_h = margin_mm, margin_mm + 10.0, 0.0
    for face in device.device_faces(robot_id, hardware):
        part = hardware.hexagon if face.part == device.HEXAGON else hardware.cube
        n = device.HEXAGON_FACES if face.part == device.HEXAGON else device.CUBE_FACES
        w_mm = 1000.0 * 2.0 * part.apothem_m * math.tan(math.pi / n)
        h_mm = 1000.0 * part.face_height_m
        if x + w_mm > page_mm[0] - margin_mm:
            x, y, row_h = margin_mm, y + row_h + 12.0, 0.0
        body.append('<rect x="%.3f" y="%.3f" width="%.3f" height="%.3f" fill="none" stroke="#999" '
                    'stroke-width="0.15"/>' % (x, y, w_mm, h_mm))
        m_mm = 1000.0 * face.marker_size_m
        body += marker_svg_parts(dictionary, face.marker_id, face.marker_size_m, x + (w_mm - m_mm) / 2.0,
                                 y + (h_mm - m_mm) / 2.0)
        body.append(_text(x, y + h_mm + 4.0, "ID %d %s face %d, %.1f mm" % (face.marker_id, face.part, face.index,
                                                                         m_mm), 2.6))
        x += w_mm + 8.0
        row_h = max(row_h, h_mm)
    body += _ruler(margin_mm, page_mm[1] - margin_mm - 6.0)
    return _svg(page_mm[0], page_mm[1], body)


def _diamond_texels(landmarks, modules):
    """Texels per square that put every square, marker and module edge on the texel grid."""
    ratio = landmarks.marker_length_m / landmarks.square_length_m
    for px in range(60, 4000):
        marker_px = px * ratio
        if abs(marker_px - round(marker_px)) < 1e-6 and round(marker_px) % modules == 0 \
                and (px - round(marker_px)) % 2 == 0 and px % 4 == 0:
            return px
    raise ValueError("no texel grid fits square %.4f m and marker %.4f m"
                     % (landmarks.square_length_m, landmarks.marker_length_m))


def landmark_sheet(landmark, landmarks, margin_mm=20.0):
    """SVG of one ChArUco diamond (its white margin included), on a page just large enough."""
    dictionary = textures.dictionary(landmarks.dictionary)
    px = _diamond_texels(landmarks, dictionary.markerSize + 2)
    image, side_m = textures.diamond_texture(dictionary, landmark.marker_ids, landmarks.square_length_m,
                                             landmarks.marker_length_m, px_per_square=px)
    side_mm = 1000.0 * side_m
    width = max(side_mm + 2 * margin_mm, RULER_MM + 2 * margin_mm)
    height = side_mm + 2 * margin_mm + 30.0
    x0 = (width - side_mm) / 2.0
    body = [_text(margin_mm, margin_mm - 6.0, "landmark %d: diamond ids %s, squares %.1f mm, markers %.1f mm, "
                  "sheet %.1f mm (%s)" % (landmark.id, list(landmark.marker_ids), 1000 * landmarks.square_length_m,
                                         1000 * landmarks.marker_length_m, side_mm, landmarks.dictionary), 4.0),
            '<rect x="%.3f" y="%.3f" width="%.3f" height="%.3f" fill="none" stroke="#999" stroke-width="0.15"/>'
            % (x0, margin_mm, side_mm, side_mm), '<g fill="black">']
    body += _svg_rects(image, x0, margin_mm, side_mm / image.shape[0]) + ["</g>"]
    body.append(_text(x0, margin_mm + side_mm + 6.0, "hang upright, centre at (%.3f, %.3f, %.3f) m of map, facing "
                      "yaw %.3f rad; survey it after hanging" % (landmark.x, landmark.y, landmark.z,
                                                                 landmark.normal_yaw), 3.0))
    body += _ruler(margin_mm, height - 14.0)
    return _svg(width, height, body)
