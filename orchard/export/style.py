"""Colours and display sizes shared by the Rerun and ROS 2 exports (RGBA, 0-255)."""

from __future__ import annotations

# tab10: one colour per robot, in robot order
ROBOT_COLORS = (
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (23, 190, 207),
    (188, 189, 34),
    (127, 127, 127),
    (214, 39, 40),
)
APPLE = (200, 30, 30, 255)
UNREACHABLE = (255, 0, 255, 255)
PAST_PICKED = (150, 150, 150, 255)  # a continuation's past: greyed out
PAST_MISSING = (90, 90, 90, 255)
WOOD = (120, 85, 55, 255)
DETOUR = (230, 30, 30, 255)
DRIVE = (170, 170, 170, 255)
WAITING = (255, 200, 0, 255)
ZONE = (40, 40, 40, 255)
BASE_HALF_SIZE_M = (0.6, 0.4, 0.3)  # the drawn base: a box on the ground (display only)


def robot_color(index: int, alpha: int = 255) -> tuple[int, int, int, int]:
    return (*ROBOT_COLORS[index % len(ROBOT_COLORS)], alpha)


def unit(rgba: tuple[int, ...]) -> tuple[float, float, float, float]:
    """RGBA in 0..1 (ROS's std_msgs/ColorRGBA)."""
    r, g, b, a = (*rgba, 255)[:4]
    return (r / 255, g / 255, b / 255, a / 255)
