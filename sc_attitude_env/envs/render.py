"""``rgb_array`` rendering with NumPy only: body axes (thick) against target axes (thin).

The axes of the body and of the target are drawn in the reference frame, seen along a fixed
oblique direction, x red, y green, z blue. No display and no matplotlib needed.
"""

from __future__ import annotations

import numpy as np

from sc_attitude_env.core.quaternion import dcm

_COLORS = np.array([[220, 40, 40], [40, 170, 40], [40, 80, 220]], dtype=np.uint8)
# Orthographic view: screen right and screen up, as reference-frame directions.
_VIEW = np.array([[0.8, -0.6, 0.0], [-0.25, -0.33, 0.91]])


def _segment(img: np.ndarray, p0: np.ndarray, p1: np.ndarray, color: np.ndarray, width: int) -> None:
    n = int(np.ceil(np.max(np.abs(p1 - p0)))) + 1
    t = np.linspace(0.0, 1.0, n)[:, None]
    pts = np.rint(p0 + t * (p1 - p0)).astype(int)
    h, w = img.shape[:2]
    r = width // 2
    for dx in range(-r, r + 1):
        for dy in range(-r, r + 1):
            x = np.clip(pts[:, 0] + dx, 0, w - 1)
            y = np.clip(pts[:, 1] + dy, 0, h - 1)
            img[y, x] = color


def render_axes(attitude: np.ndarray, target: np.ndarray, size: int = 256) -> np.ndarray:
    """(size, size, 3) uint8 image of the body axes and the target axes."""
    img = np.full((size, size, 3), 255, dtype=np.uint8)
    c = np.array([size / 2.0, size / 2.0])
    scale = 0.42 * size
    for q, width, shade in ((target, 1, 0.45), (attitude, 5, 1.0)):
        axes_ref = dcm(q)  # rows: body axes in reference components (S maps ref -> body)
        for k in range(3):
            v = _VIEW @ axes_ref[k]
            p1 = c + scale * np.array([v[0], -v[1]])
            color = (255 - shade * (255 - _COLORS[k].astype(float))).astype(np.uint8)
            _segment(img, c, p1, color, width)
    return img
