"""Frames of the robot for ``render_mode="rgb_array"``, drawn with numpy alone."""

from __future__ import annotations

import functools
import math
from typing import Tuple

import numpy as np
import numpy.typing as npt

WIDTH, HEIGHT = 480, 320
# Pixels per metre; the frame spans ±0.8 m around the reference.
SCALE = WIDTH / 1.6
FLOOR = 280
SKY, GROUND, WHEEL, BODY, MARK = (245, 245, 245), (190, 190, 190), (60, 60, 60), (40, 90, 200), (220, 40, 40)


@functools.lru_cache(maxsize=1)
def _grid() -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    rows, columns = np.mgrid[0:HEIGHT, 0:WIDTH]
    return columns.astype(np.float64), rows.astype(np.float64)


def frame(p: float, theta: float, l: float, wheel_radius: float, reference: float) -> npt.NDArray[np.uint8]:
    """The robot at axle position ``p`` and tilt ``theta`` (positive leans the body towards
    -p), its body 2·``l`` long: an RGB image of HEIGHT × WIDTH."""
    x, y = _grid()
    image = np.empty((HEIGHT, WIDTH, 3), dtype=np.uint8)
    image[:] = SKY
    image[FLOOR:] = GROUND
    mark = int(round(WIDTH / 2))
    image[FLOOR:FLOOR + 12, mark - 1:mark + 2] = MARK
    radius = max(wheel_radius * SCALE, 3.0)
    axle = (WIDTH / 2 + (p - reference) * SCALE, FLOOR - radius)
    top = (axle[0] - 2 * l * SCALE * math.sin(theta), axle[1] - 2 * l * SCALE * math.cos(theta))
    image[_segment(x, y, axle, top) <= 6.0] = BODY
    image[(x - axle[0]) ** 2 + (y - axle[1]) ** 2 <= radius**2] = WHEEL
    return image


def _segment(x: npt.NDArray[np.float64], y: npt.NDArray[np.float64], start: Tuple[float, float],
             end: Tuple[float, float]) -> npt.NDArray[np.float64]:
    """Each pixel's distance from the segment ``start`` - ``end``."""
    dx, dy = end[0] - start[0], end[1] - start[1]
    length = dx * dx + dy * dy or 1.0
    t = np.clip(((x - start[0]) * dx + (y - start[1]) * dy) / length, 0.0, 1.0)
    return np.asarray(np.hypot(x - start[0] - t * dx, y - start[1] - t * dy))
