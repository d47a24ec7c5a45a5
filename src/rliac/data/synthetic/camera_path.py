"""The camera's path through a room or a corridor.

A Kinect on a robot: OpenCV axes (x right, y down, z forward), ``CAMERA_ABOVE_TABLE_M``
(0.45-0.7 m) above the table top on average, so about 1.2-1.45 m high, no systematic
roll.  In a room it moves along an arc of 200-300 degrees of an ellipse around the table
(``CAMERA_CLEARANCE_M`` from its edge) while looking at the table; radius, height,
look-at point, yaw, pitch and roll carry smooth wobbles that are functions of the arc
angle, so a frame-to-frame step is a few cm and 1-3 degrees.  Short sequences cover a
shorter arc (at most ``MAX_ARC_STEP_DEG`` per frame) rather than taking larger steps.
In a corridor the camera drives along the corridor at ``CORRIDOR_STEP_M`` per frame
with smooth lateral, yaw and pitch wobble.
"""

from __future__ import annotations

import math

import numpy as np

from rliac.data.synthetic.parts import rot_z

MAX_ARC_STEP_DEG = 1.7
"""Largest step of the arc angle between successive room frames (degrees)."""
CORRIDOR_STEP_M = 0.045
"""Distance driven between successive corridor frames (m)."""
CAMERA_CLEARANCE_M = (0.35, 0.55)
"""Range of the distance of the camera's path from the table's edge (m)."""
CAMERA_ABOVE_TABLE_M = (0.45, 0.7)
"""Range of the camera's mean height above the table top (m)."""
LOOK_AT_ABOVE_TABLE_M = (-0.05, 0.1)
"""Range of the height above the table top of the point the camera looks at, above the
table's centre (m): the camera looks down 20-35 degrees, as in the real frames."""


def look_rotation(forward, roll: float = 0.0) -> np.ndarray:
    """World-from-camera rotation (3, 3), OpenCV axes, camera z along ``forward``, no roll
    about it except ``roll`` (rad); world z is up."""
    f = np.asarray(forward, float)
    f = f / np.linalg.norm(f)
    right = np.cross(f, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    down = np.cross(f, right)
    c, s = math.cos(roll), math.sin(roll)
    x = c * right + s * down
    y = -s * right + c * down
    return np.stack([x, y, f], axis=1)


def _wobble(rng: np.random.Generator, amplitude: float, freqs=(0.8, 3.0), n: int = 3):
    """Smooth random function ``g(s)``: a sum of ``n`` sinusoids with frequencies (cycles per
    unit of ``s``) in ``freqs`` and total amplitude about ``amplitude``."""
    f = rng.uniform(*freqs, size=n)
    ph = rng.uniform(0, 2 * np.pi, size=n)
    a = rng.uniform(0.5, 1.0, size=n)
    a *= amplitude / a.sum()

    def g(s: np.ndarray) -> np.ndarray:
        return (a * np.sin(2 * np.pi * f * np.asarray(s, float)[..., None] + ph)).sum(axis=-1)

    return g


def _poses(position, forward, roll) -> np.ndarray:
    n = len(position)
    poses = np.tile(np.eye(4), (n, 1, 1))
    for i in range(n):
        poses[i, :3, :3] = look_rotation(forward[i], roll[i])
        poses[i, :3, 3] = position[i]
    return poses


def room_trajectory(rng: np.random.Generator, meta: dict, n_frames: int) -> np.ndarray:
    """Camera poses (n_frames, 4, 4) world-from-camera along an arc around the table.

    ``meta`` holds the table layout written by :func:`build_room` (``path_centre``,
    ``path_axes``, ``path_yaw``, ``arc_start``, ``arc_sweep``, ``look_at``).
    """
    cx, cy = meta["path_centre"]
    a0, b0 = meta["path_axes"]
    yaw0 = meta["path_yaw"]
    sweep = min(meta["arc_sweep"], math.radians(MAX_ARC_STEP_DEG) * max(n_frames - 1, 0))
    theta = meta["arc_start"] + sweep * np.linspace(0.0, 1.0, n_frames)
    turn = theta / (2 * np.pi)  # wobble frequencies are in cycles per turn around the table
    radius = _wobble(rng, 0.12, (2.0, 6.0))(turn)
    height = meta["camera_height_m"] + _wobble(rng, 0.04, (1.0, 4.0))(turn)
    look_dx = _wobble(rng, 0.15, (1.0, 3.0))(turn)
    look_dy = _wobble(rng, 0.15, (1.0, 3.0))(turn)
    yaw_off = np.radians(_wobble(rng, 4.0, (2.0, 5.0))(turn))
    pitch_off = np.radians(_wobble(rng, 2.0, (2.0, 5.0))(turn))
    roll = np.radians(_wobble(rng, 1.0, (2.0, 5.0))(turn))
    local = np.stack([(a0 + radius) * np.cos(theta), (b0 + radius) * np.sin(theta)], axis=1)
    pos_xy = local @ rot_z(yaw0)[:2, :2].T + [cx, cy]
    position = np.column_stack([pos_xy, height])
    tx, ty, tz = meta["look_at"]
    target = np.column_stack([tx + look_dx, ty + look_dy, np.full(n_frames, tz)])
    forward = target - position
    yaw = np.arctan2(forward[:, 1], forward[:, 0]) + yaw_off
    horiz = np.hypot(forward[:, 0], forward[:, 1])
    pitch = np.arctan2(-forward[:, 2], horiz) + pitch_off  # positive = looking down
    fwd = np.column_stack(
        [np.cos(pitch) * np.cos(yaw), np.cos(pitch) * np.sin(yaw), -np.sin(pitch)]
    )
    return _poses(position, fwd, roll)


def corridor_trajectory(rng: np.random.Generator, meta: dict, n_frames: int) -> np.ndarray:
    """Camera poses (n_frames, 4, 4) world-from-camera driving along the corridor (+x)."""
    length = meta["length_m"]
    x0 = rng.uniform(0.8, 1.4)
    travel = min(CORRIDOR_STEP_M * max(n_frames - 1, 0), length - x0 - 1.2)
    s = x0 + travel * np.linspace(0.0, 1.0, n_frames)
    half_w = meta["width_m"] / 2
    y = _wobble(rng, min(0.25, half_w - 0.6), (0.08, 0.25))(s)
    height = meta["camera_height_m"] + _wobble(rng, 0.03, (0.1, 0.4))(s)
    yaw = np.radians(_wobble(rng, 16.0, (0.08, 0.3))(s))
    pitch = np.radians(meta["camera_pitch_deg"] + _wobble(rng, 2.0, (0.1, 0.5))(s))
    roll = np.radians(_wobble(rng, 1.0, (0.1, 0.5))(s))
    position = np.column_stack([s, y, height])
    fwd = np.column_stack(
        [np.cos(pitch) * np.cos(yaw), np.cos(pitch) * np.sin(yaw), -np.sin(pitch)]
    )
    return _poses(position, fwd, roll)
