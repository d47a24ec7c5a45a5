"""Parts: the triangle meshes a scene is made of, and the frames they are placed in.

A part is a triangle mesh built with Open3D (``TriangleMesh.create_box /
create_cylinder / create_sphere / create_torus``) in world coordinates, with a
material, a shading model (flat face normals, interpolated vertex normals, or analytic
cylinder normals), a texture frame and an object instance (0 for everything that is not
a ground-truth object).  Each part is one geometry of the raycasting scene
(:class:`rliac.data.synthetic.render.SceneModel`), so the geometry id of a hit names
the part.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rliac._open3d import import_open3d
from rliac.data.synthetic.materials import Material

SHADING_FLAT, SHADING_SMOOTH, SHADING_CYLINDER = 0, 1, 2


def rot_z(yaw: float) -> np.ndarray:
    """Rotation about +z by ``yaw`` (rad), shape (3, 3)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_y(angle: float) -> np.ndarray:
    """Rotation about +y by ``angle`` (rad), shape (3, 3)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_align_z(axis) -> np.ndarray:
    """A rotation (3, 3) taking +z to the unit vector ``axis``."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    ref = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(ref, a)
    x /= np.linalg.norm(x)
    y = np.cross(a, x)
    return np.stack([x, y, a], axis=1)


def _arrays(mesh) -> tuple[np.ndarray, np.ndarray]:
    return np.asarray(mesh.vertices, float).copy(), np.asarray(mesh.triangles, np.int64).copy()


@dataclass
class Part:
    """One raycast geometry.

    Attributes
    ----------
    vertices : ndarray, (V, 3) float64, world coordinates (m)
    triangles : ndarray, (T, 3) int64
    material : Material
    instance : int
        Ground-truth object instance (1..255), 0 for non-objects.
    shading : int
        ``SHADING_FLAT`` (face normals), ``SHADING_SMOOTH`` (interpolated vertex normals)
        or ``SHADING_CYLINDER`` (radial normals about ``axis`` through ``centre``; caps flat).
    centre, axis : ndarray, (3,) float64
        Cylinder axis (only for ``SHADING_CYLINDER``).
    texture_rotation : ndarray, (3, 3) float64
        World-from-texture rotation; texture coordinates are
        ``texture_rotation.T @ (x - centre) + texture_offset``.
    texture_offset : ndarray, (3,) float64
    vertex_normals : ndarray or None, (V, 3) float64
    """

    vertices: np.ndarray
    triangles: np.ndarray
    material: Material
    instance: int = 0
    shading: int = SHADING_FLAT
    centre: np.ndarray = field(default_factory=lambda: np.zeros(3))
    axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    texture_rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    texture_offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    vertex_normals: np.ndarray | None = None


def box_part(
    size,
    centre,
    mat: Material,
    yaw: float = 0.0,
    instance: int = 0,
    rotation: np.ndarray | None = None,
    offset=None,
) -> Part:
    """Axis-aligned (then rotated by ``yaw`` about z, or by ``rotation``) box part.

    ``size`` (3,) in m along its local x, y, z; ``centre`` (3,) world (m).
    """
    o3d = import_open3d()
    size = np.asarray(size, float)
    v, t = _arrays(o3d.geometry.TriangleMesh.create_box(*size))
    rot = rot_z(yaw) if rotation is None else np.asarray(rotation, float)
    c = np.asarray(centre, float)
    v = (v - size / 2) @ rot.T + c
    return Part(
        v,
        t,
        mat,
        instance,
        SHADING_FLAT,
        c,
        rot[:, 2],
        rot,
        np.zeros(3) if offset is None else np.asarray(offset, float),
    )


def cylinder_part(
    radius,
    height,
    centre,
    axis,
    mat: Material,
    instance: int = 0,
    resolution: int = 40,
    offset=None,
) -> Part:
    """Closed cylinder of ``radius``/``height`` (m) centred at ``centre`` along ``axis``."""
    o3d = import_open3d()
    v, t = _arrays(o3d.geometry.TriangleMesh.create_cylinder(radius, height, resolution, 1))
    rot = rot_align_z(axis)
    c = np.asarray(centre, float)
    v = v @ rot.T + c
    return Part(
        v,
        t,
        mat,
        instance,
        SHADING_CYLINDER,
        c,
        rot[:, 2],
        rot,
        np.zeros(3) if offset is None else np.asarray(offset, float),
    )


def _smooth_part(mesh, rotation, centre, mat, instance, offset=None) -> Part:
    mesh.compute_vertex_normals()
    v, t = _arrays(mesh)
    n = np.asarray(mesh.vertex_normals, float) @ rotation.T
    c = np.asarray(centre, float)
    return Part(
        v @ rotation.T + c,
        t,
        mat,
        instance,
        SHADING_SMOOTH,
        c,
        rotation[:, 2],
        rotation,
        np.zeros(3) if offset is None else np.asarray(offset, float),
        n,
    )


def shell_part(
    radius,
    scale_z,
    centre,
    mat: Material,
    upper: bool,
    instance: int = 0,
    yaw: float = 0.0,
    resolution: int = 24,
) -> Part:
    """Open half of an ellipsoid (radius ``radius``, half-height ``radius*scale_z``, m).

    ``upper=True`` keeps the dome above the centre (cap crown), ``False`` the cup below it
    (bowl).  The surface is open: a ray sees its inside as well.
    """
    o3d = import_open3d()
    mesh = o3d.geometry.TriangleMesh.create_sphere(radius, resolution)
    v = np.asarray(mesh.vertices, float)
    t = np.asarray(mesh.triangles)
    zt = v[t, 2]
    keep = (zt >= -1e-9).all(axis=1) if upper else (zt <= 1e-9).all(axis=1)
    mesh.triangles = o3d.utility.Vector3iVector(t[keep])
    mesh.remove_unreferenced_vertices()
    mesh.vertices = o3d.utility.Vector3dVector(np.asarray(mesh.vertices) * [1.0, 1.0, scale_z])
    return _smooth_part(mesh, rot_z(yaw), centre, mat, instance)


def sphere_part(radius, centre, mat: Material, instance: int = 0, resolution: int = 16) -> Part:
    """Sphere of ``radius`` (m) at ``centre``."""
    o3d = import_open3d()
    mesh = o3d.geometry.TriangleMesh.create_sphere(radius, resolution)
    return _smooth_part(mesh, np.eye(3), centre, mat, instance)


def torus_part(radius, tube_radius, centre, axis, mat: Material, instance: int = 0) -> Part:
    """Torus of ring ``radius`` and ``tube_radius`` (m) around ``axis`` through ``centre``."""
    o3d = import_open3d()
    mesh = o3d.geometry.TriangleMesh.create_torus(radius, tube_radius, 24, 10)
    return _smooth_part(mesh, rot_align_z(axis), centre, mat, instance)


def to_world(local_xy, centre_xy, yaw: float) -> tuple[float, float]:
    c, s = math.cos(yaw), math.sin(yaw)
    lx, ly = local_xy
    return centre_xy[0] + c * lx - s * ly, centre_xy[1] + s * lx + c * ly


def wall_frame(wall: int, half_w: float, half_d: float):
    """(point on wall at floor for s=0, along-wall unit vector, inward normal, yaw) of a wall.

    Walls: 0 at x = -half_w, 1 at x = +half_w, 2 at y = -half_d, 3 at y = +half_d.
    """
    if wall == 0:
        return np.array([-half_w, 0, 0.0]), np.array([0, 1, 0.0]), np.array([1, 0, 0.0]), 0.0
    if wall == 1:
        return np.array([half_w, 0, 0.0]), np.array([0, -1, 0.0]), np.array([-1, 0, 0.0]), np.pi
    if wall == 2:
        return (
            np.array([0, -half_d, 0.0]),
            np.array([-1, 0, 0.0]),
            np.array([0, 1, 0.0]),
            np.pi / 2,
        )
    return np.array([0, half_d, 0.0]), np.array([1, 0, 0.0]), np.array([0, -1, 0.0]), -np.pi / 2


WALL_TEXTURE = np.array([[0, 0, 1.0], [1, 0, 0], [0, 1, 0]])
"""Box-from-texture axes of wall-mounted boxes (box x = wall normal, y = along, z = up):
texture z runs along the wall, so stripes are vertical."""


def on_wall(wall_geom, s: float, depth_from_wall: float, z: float) -> np.ndarray:
    base, along, inward, _ = wall_geom
    return base + along * s + inward * depth_from_wall + np.array([0, 0, z])
