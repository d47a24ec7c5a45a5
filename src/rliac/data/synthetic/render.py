"""The scene model of a sequence and its RGB-D renderer.

Every sequence is one static scene made of parts (:mod:`rliac.data.synthetic.parts`),
each added to an ``open3d.t.geometry.RaycastingScene`` as its own geometry, so the
geometry id of a hit names the part, its material and its object instance.

Shading is Lambert from point lights (the key light casts shadows, found with a second
ray cast from one pixel in ``SHADOW_STRIDE`` x ``SHADOW_STRIDE``) plus a hemispheric
ambient term, Blinn-Phong highlights on glossy parts and a fake environment reflection
on the screen; then a smooth per-frame exposure gain, vignetting, a slight blur and
Gaussian pixel noise, quantised to uint8.  Depth comes from the sensor model of
:mod:`rliac.data.synthetic.sensor`.
"""

from __future__ import annotations

import contextlib
import functools
import math
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np

from rliac._open3d import import_open3d
from rliac.data.synthetic.materials import (
    TEX_CHECKER,
    TEX_CLOUD,
    TEX_PLAIN,
    TEX_STRIPES,
    TEX_WOOD,
    Material,
)
from rliac.data.synthetic.parts import SHADING_CYLINDER, SHADING_SMOOTH, Part
from rliac.data.synthetic.sensor import disparity_distortion, kinect_depth, noise_field

SHADOW_STRIDE = 2
"""Shadow rays are cast from one pixel in SHADOW_STRIDE x SHADOW_STRIDE (images >= 320 wide)."""
SHADOW_FACTOR = 0.15
"""Fraction of the key light's direct light that reaches a shadowed point."""
LIGHT_RANGE_M = 8.0
"""Lights farther than this from the camera are not evaluated (corridor ceiling lights)."""
_N_WAVES = 5


@dataclass(frozen=True)
class Light:
    """Point light at ``position_m`` (3,) with ``power`` and optional shadows."""

    position_m: tuple[float, float, float]
    power: float
    falloff_m: float = 3.0
    shadows: bool = False


@dataclass(frozen=True)
class RenderedFrame:
    """One rendered RGB-D frame.

    Attributes
    ----------
    rgb : ndarray, (H, W, 3) uint8
    depth_mm : ndarray, (H, W) uint16
        Kinect-like z-depth in mm, 0 = no measurement.
    mask : ndarray, (H, W) uint8
        Exact object instance per pixel, 0 = not an object.
    z_true_m : ndarray, (H, W) float32
        Exact z-depth of the first hit (m), ``inf`` where the ray hits nothing.
    screen : ndarray, (H, W) bool
        Pixels that see a surface without depth return (the wall display's screen).
    """

    rgb: np.ndarray
    depth_mm: np.ndarray
    mask: np.ndarray
    z_true_m: np.ndarray
    screen: np.ndarray


class SceneModel:
    """A static raycast scene with materials and ground-truth objects.

    Parameters
    ----------
    parts : list of Part
    lights : list of Light
    objects : list of dict
        Ground-truth object descriptions (instance, category, colour...), in instance order.
    meta : dict
        Extra scene facts (room size, difficulty, ...) for the info file.
    ambient : float
        Ambient light level.
    seed : int
        Seed of the texture patterns and of the stationary noise fields that frames crop
        their sensor noise from.
    """

    def __init__(
        self,
        parts: list[Part],
        lights: list[Light],
        objects: list[dict],
        meta: dict[str, Any],
        ambient: float = 0.38,
        seed: int = 0,
    ) -> None:
        o3d = import_open3d()
        self.parts = parts
        self.lights = lights
        self.objects = objects
        self.meta = meta
        self.ambient = float(ambient)
        self._scene = o3d.t.geometry.RaycastingScene()
        mats: list[Material] = []
        mat_index: dict[int, int] = {}
        n = len(parts)
        self.part_material = np.zeros(n + 1, np.int32)
        self.part_instance = np.zeros(n + 1, np.uint8)
        self.part_shading = np.zeros(n + 1, np.int8)
        self.part_centre = np.zeros((n + 1, 3), np.float32)
        self.part_axis = np.zeros((n + 1, 3), np.float32)
        self.part_texture = np.zeros((n + 1, 3, 4), np.float32)
        self.tri_offset = np.zeros(n + 1, np.int64)
        tri_normals = []
        offset = 0
        for k, p in enumerate(parts):
            gid = self._scene.add_triangles(
                p.vertices.astype(np.float32), p.triangles.astype(np.uint32)
            )
            if gid != k:  # pragma: no cover - Open3D numbers geometries in order
                raise RuntimeError("unexpected geometry id")
            if id(p.material) not in mat_index:
                mat_index[id(p.material)] = len(mats)
                mats.append(p.material)
            self.part_material[k] = mat_index[id(p.material)]
            self.part_instance[k] = p.instance
            self.part_shading[k] = p.shading
            self.part_centre[k] = p.centre
            self.part_axis[k] = p.axis
            r_t = p.texture_rotation.T
            self.part_texture[k, :, :3] = r_t
            self.part_texture[k, :, 3] = -r_t @ p.centre + p.texture_offset
            self.tri_offset[k] = offset
            if p.vertex_normals is not None:
                tri_normals.append(p.vertex_normals[p.triangles])
            else:
                tri_normals.append(np.zeros((len(p.triangles), 3, 3)))
            offset += len(p.triangles)
        self.tri_vertex_normals = np.concatenate(tri_normals).astype(np.float32)
        self.materials = mats
        m = len(mats)
        self.mat_palette = np.stack([mt.palette for mt in mats]).astype(np.float32)
        self.mat_texture = np.array([mt.texture for mt in mats], np.int8)
        self.mat_scale = np.array([mt.scale_m for mt in mats], np.float32)
        self.mat_contrast = np.array([mt.contrast for mt in mats], np.float32)
        self.mat_gloss = np.array([mt.gloss for mt in mats] + [0.0], np.float32)
        self.mat_no_depth = np.array([mt.no_depth for mt in mats] + [True], bool)
        self.mat_reflective = np.array([mt.reflective for mt in mats] + [False], bool)
        # The miss "part" (index n) gets a black dummy material m.
        self.part_material[n] = m
        wave_rng = np.random.default_rng(np.random.SeedSequence([int(seed), 7]))
        dirs = wave_rng.normal(size=(m, _N_WAVES, 3))
        dirs /= np.linalg.norm(dirs, axis=2, keepdims=True)
        freq = wave_rng.uniform(0.6, 1.6, size=(m, _N_WAVES, 1))
        self.mat_waves = (dirs * freq * 2 * np.pi / self.mat_scale[:, None, None]).astype(
            np.float32
        )
        self.mat_phase = wave_rng.uniform(0, 2 * np.pi, size=(m, _N_WAVES)).astype(np.float32)
        self.mat_seed = wave_rng.integers(1, 2**31, size=m).astype(np.uint32)
        self._ray_cache: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}
        self._noise_seed = int(seed)
        self._noise_cache: dict[tuple[int, int], np.ndarray] = {}

    def _distortion(self, h: int, w: int) -> np.ndarray:
        """The sensor's disparity distortion (h, w) float32 (1/m) of this scene
        (:func:`rliac.data.synthetic.sensor.disparity_distortion`), made once per size."""
        key = (-h, -w)
        if key not in self._noise_cache:
            self._noise_cache[key] = disparity_distortion(self._noise_seed, h, w)
        return self._noise_cache[key]

    def _noise(self, rng: np.random.Generator, h: int, w: int) -> np.ndarray:
        """Sensor noise of one frame, (h, w, 5) float32: 3 RGB and 1 depth standard
        normals, 1 uniform in [0, 1).

        Cropped at a random offset (drawn from ``rng``) from the scene's (2h, 2w, 5)
        :func:`rliac.data.synthetic.sensor.noise_field`, made once per size: within a
        frame the values are independent, and a crop costs far less than drawing ~5
        values per pixel for every frame.
        """
        if (h, w) not in self._noise_cache:
            self._noise_cache[(h, w)] = noise_field(self._noise_seed, h, w)
        oy, ox = int(rng.integers(0, h)), int(rng.integers(0, w))
        return self._noise_cache[(h, w)][oy : oy + h, ox : ox + w]

    # ----------------------------------------------------------------- rays

    def _camera_rays(self, intrinsics) -> tuple[np.ndarray, np.ndarray]:
        """Camera-frame ray directions (H*W, 3) float32 with z = 1, and vignetting (H*W,)."""
        key = (
            intrinsics.fx,
            intrinsics.fy,
            intrinsics.cx,
            intrinsics.cy,
            intrinsics.width,
            intrinsics.height,
        )
        if key not in self._ray_cache:
            w, h = int(intrinsics.width), int(intrinsics.height)
            u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
            d = np.stack(
                [
                    (u - intrinsics.cx) / intrinsics.fx,
                    (v - intrinsics.cy) / intrinsics.fy,
                    np.ones_like(u),
                ],
                axis=-1,
            ).reshape(-1, 3)
            r2 = ((u - (w - 1) / 2) ** 2 + (v - (h - 1) / 2) ** 2) / (
                ((w - 1) / 2) ** 2 + ((h - 1) / 2) ** 2
            )
            vignette = (1.0 - 0.22 * r2).reshape(-1)
            self._ray_cache[key] = (d.astype(np.float32), vignette.astype(np.float32))
        return self._ray_cache[key]

    def raycast(self, world_from_camera: np.ndarray, intrinsics) -> dict[str, np.ndarray]:
        """Cast one ray per pixel.

        Parameters
        ----------
        world_from_camera : ndarray, (4, 4) float
            Camera pose (OpenCV camera axes) in the scene frame.
        intrinsics : Intrinsics
            Pinhole model (fx, fy, cx, cy, width, height), 0-indexed pixel centres.

        Returns
        -------
        dict
            ``z_m`` (N,) float32 z-depth (inf = miss), ``part`` (N,) int64 part index
            (``len(parts)`` = miss), ``prim`` (N,) int64, ``uv`` (N, 2) float32,
            ``face_normal`` (N, 3) float32, ``dirs`` (N, 3) float32 world ray directions
            (camera z component 1), ``origin`` (3,) float32; N = H*W in row-major order.
        """
        with _one_blas_thread():
            return self._raycast(world_from_camera, intrinsics)

    def _raycast(self, world_from_camera, intrinsics):
        o3d = import_open3d()
        d_cam, _ = self._camera_rays(intrinsics)
        rot = np.asarray(world_from_camera, np.float32)[:3, :3]
        origin = np.asarray(world_from_camera, np.float32)[:3, 3]
        dirs = d_cam @ rot.T
        rays = np.empty((len(dirs), 6), np.float32)
        rays[:, :3] = origin
        rays[:, 3:] = dirs
        res = self._scene.cast_rays(o3d.core.Tensor(rays))
        z = res["t_hit"].numpy()
        gid = res["geometry_ids"].numpy().astype(np.int64)
        miss = ~np.isfinite(z)
        gid[miss] = len(self.parts)
        prim = res["primitive_ids"].numpy().astype(np.int64)
        prim[miss] = 0
        return {
            "z_m": z,
            "part": gid,
            "prim": prim,
            "uv": res["primitive_uvs"].numpy(),
            "face_normal": res["primitive_normals"].numpy(),
            "dirs": dirs,
            "origin": origin,
        }

    # ----------------------------------------------------------------- render

    def render(
        self,
        world_from_camera: np.ndarray,
        intrinsics,
        rng: np.random.Generator,
        exposure: float = 1.0,
        max_depth_m: float = 4.0,
    ) -> RenderedFrame:
        """Render one frame (RGB, Kinect-like depth, exact mask).

        Parameters
        ----------
        world_from_camera : ndarray, (4, 4) float
            Camera pose in the scene frame, OpenCV camera axes.
        intrinsics : Intrinsics
        rng : numpy.random.Generator
            Source of the sensor noise of this frame.
        exposure : float
            Global gain of the colour camera.
        max_depth_m : float
            Farthest depth returned (m).
        """
        with _one_blas_thread():
            return self._render(world_from_camera, intrinsics, rng, exposure, max_depth_m)

    def _render(self, world_from_camera, intrinsics, rng, exposure, max_depth_m):
        h, w = int(intrinsics.height), int(intrinsics.width)
        hits = self._raycast(world_from_camera, intrinsics)
        z = hits["z_m"]
        part = hits["part"]
        hit = np.isfinite(z)
        # Shading works on pixels sorted by part, so that every part is one slice.
        order = np.argsort(part.astype(np.int16), kind="stable")
        counts = np.bincount(part, minlength=len(self.parts) + 1)
        bounds = np.concatenate([[0], np.cumsum(counts)])
        part_s = part[order]
        dirs_s = hits["dirs"][order]
        z_s = np.where(hit, z, 0.0).astype(np.float32)[order]
        x_s = hits["origin"] + dirs_s * z_s[:, None]
        normal_s = hits["face_normal"][order]
        albedo_s = np.empty_like(x_s)
        for k in np.flatnonzero(counts):
            sl = slice(bounds[k], bounds[k + 1])
            if k == len(self.parts):  # misses
                albedo_s[sl] = 0.0
                continue
            if self.part_shading[k] == SHADING_SMOOTH:
                idx = order[sl]
                self._part_normals(k, x_s[sl], normal_s[sl], hits["prim"][idx], hits["uv"][idx])
            else:
                self._part_normals(k, x_s[sl], normal_s[sl], None, None)
            a = self.part_texture[k]
            albedo_s[sl] = self._texture(int(self.part_material[k]), x_s[sl] @ a[:, :3].T + a[:, 3])
        view_s = dirs_s * (1.0 / _row_norm(dirs_s))[:, None]
        cos_s = _rowdot(normal_s, view_s)
        normal_s *= np.where(cos_s > 0, np.float32(-1.0), np.float32(1.0))[:, None]
        mat_s = self.part_material[part_s]
        lit = self._key_light_visibility(hits, h, w)
        rgb_s = self._shade(
            x_s,
            normal_s,
            view_s,
            mat_s,
            albedo_s,
            hits["origin"],
            None if lit is None else lit[order],
        )
        rgb_lin = np.empty_like(rgb_s)
        rgb_lin[order] = rgb_s
        cos_v = np.empty_like(cos_s)
        cos_v[order] = np.abs(cos_s)
        _, vignette = self._camera_rays(intrinsics)
        rgb_lin *= (np.float32(255.0 * exposure) * vignette)[:, None]
        rgb = rgb_lin.reshape(h, w, 3)
        sigma_blur = 0.55 * w / 640.0
        if sigma_blur >= 0.3:
            rgb = cv2.GaussianBlur(rgb, (0, 0), sigma_blur)
        noise = self._noise(rng, h, w)
        rgb += noise[..., :3] * np.float32(2.2)
        rgb8 = np.clip(np.rint(rgb), 0, 255).astype(np.uint8)
        mat = self.part_material[part]
        screen = (self.mat_no_depth[mat] & hit).reshape(h, w)
        depth_mm = kinect_depth(
            z.reshape(h, w),
            cos_v.reshape(h, w),
            screen,
            intrinsics.fx,
            self._distortion(h, w),
            rng,
            max_depth_m,
            noise[..., 3],
            noise[..., 4],
        )
        mask = self.part_instance[part].reshape(h, w)
        z_true = np.where(hit, z, np.inf).astype(np.float32).reshape(h, w)
        return RenderedFrame(rgb8, depth_mm, mask, z_true, screen)

    def _part_normals(self, k: int, x, normal, prim, uv) -> None:
        """Overwrite ``normal`` (K, 3) float32 in place with the unit shading normals of the
        hits ``x`` (K, 3) on part ``k`` (triangles ``prim`` (K,), barycentric ``uv`` (K, 2))."""
        shading = self.part_shading[k]
        if shading == SHADING_SMOOTH:
            tri = self.tri_vertex_normals[self.tri_offset[k] + prim]
            u, v = uv[:, :1], uv[:, 1:]
            normal[:] = tri[:, 0] * (1 - u - v) + tri[:, 1] * u + tri[:, 2] * v
        elif shading == SHADING_CYLINDER:
            axis = self.part_axis[k]
            side = np.abs(_matvec(normal, axis)) < 0.5
            rel = x - self.part_centre[k]
            radial = rel - np.outer(_matvec(rel, axis), axis)
            normal[side] = radial[side]
        else:
            return
        normal *= (1.0 / np.maximum(_row_norm(normal), 1e-9))[:, None]

    def _texture(self, m: int, p: np.ndarray) -> np.ndarray:
        """Albedo (K, 3) of material ``m`` at texture-frame points ``p`` (K, 3) (m)."""
        pal = self.mat_palette[m]
        kind = int(self.mat_texture[m])
        scale = float(self.mat_scale[m])
        contrast = float(self.mat_contrast[m])
        if kind == TEX_PLAIN:
            return np.broadcast_to(pal[0], p.shape).astype(np.float32)
        cloud = self._cloud(m, p)
        if kind == TEX_CLOUD:
            t = np.clip(0.5 + 0.45 * cloud, 0.0, 1.0)[:, None] * contrast
            return pal[0] * (1 - t) + pal[1] * t
        if kind == TEX_WOOD:
            r = np.sqrt(p[:, 1] ** 2 + (p[:, 2] * 0.3) ** 2) / scale + 0.8 * cloud
            plank = np.floor(p[:, 1] / (scale * 6.0))
            f = (r + 0.37 * plank) % 1.0
            t = (np.clip(np.abs(f - 0.5) * 2.0, 0, 1) ** 3)[:, None] * contrast
            base = pal[0] * (1 - 0.12 * contrast * (plank % 2))[:, None]
            return base * (1 - t) + pal[1] * t
        cell = np.floor(p / scale).astype(np.int64)
        if kind == TEX_CHECKER:
            odd = (cell.sum(axis=1) & 1).astype(np.float32)[:, None] * contrast
            col = pal[0] * (1 - odd) + pal[1] * odd
            return col * (1.0 + 0.04 * cloud)[:, None]
        if kind == TEX_STRIPES:
            f = (p[:, 2] / scale) % 1.0
            band = (f < 0.35).astype(np.float32) + (f > 0.8).astype(np.float32) * 2
            col = pal[0] + (np.take(pal, band.astype(np.int64), axis=0) - pal[0]) * contrast
            return col * (1.0 + 0.04 * cloud)[:, None]
        # TEX_CELLS: palette colour per hashed cell (half-period offset in odd rows).
        cell[:, 0] = np.floor(p[:, 0] / scale + 0.5 * (cell[:, 2] & 1)).astype(np.int64)
        h = _hash3(cell, int(self.mat_seed[m]))
        idx = (h % np.uint32(4)).astype(np.int64)
        col = pal[0] + (pal[idx] - pal[0]) * contrast
        return col * (1.0 + 0.05 * cloud)[:, None]

    def _cloud(self, m: int, p: np.ndarray) -> np.ndarray:
        """Smooth pseudo-noise (K,) of roughly unit variance, sum of random sinusoids."""
        arg = p @ self.mat_waves[m].T + self.mat_phase[m]
        return _matvec(np.sin(arg), np.full(_N_WAVES, math.sqrt(2.0 / _N_WAVES), np.float32))

    def _key_light_visibility(self, hits: dict[str, np.ndarray], h: int, w: int):
        """Shadow factor (N,) float32 of the first shadow-casting light, image order.

        1 where the light is visible, ``SHADOW_FACTOR`` where it is occluded; the shadow
        rays are cast from every ``SHADOW_STRIDE``-th pixel in each direction and the result
        repeated over the block.  None if no light casts shadows.
        """
        lights = [lt for lt in self.lights if lt.shadows]
        if not lights:
            return None
        o3d = import_open3d()
        stride = SHADOW_STRIDE if w >= 320 else 1
        grid = np.arange(h * w).reshape(h, w)[::stride, ::stride].ravel()
        z = hits["z_m"][grid]
        z = np.where(np.isfinite(z), z, 0.0).astype(np.float32)
        dirs = hits["dirs"][grid]
        x = hits["origin"] + dirs * z[:, None]
        n = hits["face_normal"][grid]
        n *= np.where(_rowdot(n, dirs) > 0, np.float32(-1.0), np.float32(1.0))[:, None]
        pos = np.asarray(lights[0].position_m, np.float32)
        rays = np.empty((len(grid), 6), np.float32)
        np.multiply(n, np.float32(2e-3), out=rays[:, :3])
        rays[:, :3] += x
        np.subtract(pos, x, out=rays[:, 3:])
        occ = self._scene.test_occlusions(o3d.core.Tensor(rays), tnear=0.0, tfar=0.999).numpy()
        lit = np.where(occ, np.float32(SHADOW_FACTOR), np.float32(1.0))
        gh, gw = -(-h // stride), -(-w // stride)
        lit = np.repeat(np.repeat(lit.reshape(gh, gw), stride, 0), stride, 1)[:h, :w]
        return np.ascontiguousarray(lit).ravel()

    def _shade(self, x, normal, view, mat, albedo, camera=None, lit=None) -> np.ndarray:
        """Linear RGB (N, 3) float32 in [0, ~1] from Lambert + ambient + highlights.

        ``x``, ``normal`` (facing the camera), ``view`` (unit ray directions) and
        ``albedo`` are (N, 3) float32, ``mat`` (N,) material indices, ``lit`` (N,) the
        shadow factor of the first shadow-casting light.  Lights farther than
        ``LIGHT_RANGE_M`` from ``camera`` (3,) are skipped.
        """
        light = np.float32(self.ambient) + np.float32(0.12) * normal[:, 2]
        xx = _rowdot(x, x)
        nx = _rowdot(normal, x)
        glossy = np.flatnonzero(self.mat_gloss[mat] > 0)
        spec = np.zeros(len(glossy), np.float32)
        for li, lt in enumerate(self.lights):
            pos = np.asarray(lt.position_m, np.float32)
            if camera is not None and np.linalg.norm(pos - camera) > LIGHT_RANGE_M:
                continue
            # |L - x|^2 and n.(L - x) without (N, 3) temporaries
            dist2 = np.maximum(xx - 2.0 * _matvec(x, pos) + pos @ pos, 1e-12)
            inv_d = 1.0 / np.sqrt(dist2)
            lam = np.maximum((_matvec(normal, pos) - nx) * inv_d, 0.0)
            power = np.float32(lt.power) / (1.0 + dist2 * np.float32(1.0 / lt.falloff_m**2))
            if lt.shadows and lit is not None:
                lam *= lit
                lit = None  # only the first shadow-casting light has shadows
            light += lam * power
            if li == 0 and glossy.size:
                ldir = (pos - x[glossy]) * inv_d[glossy, None]
                half = ldir - view[glossy]
                half *= (1.0 / np.maximum(_row_norm(half), 1e-6))[:, None]
                cos_h = np.maximum(_rowdot(normal[glossy], half), 0.0)
                spec += cos_h**40 * power[glossy] * (lam[glossy] > 0)
        rgb = albedo * light[:, None]
        if glossy.size:
            rgb[glossy] += (spec * self.mat_gloss[mat[glossy]])[:, None]
        refl = np.flatnonzero(self.mat_reflective[mat])
        if refl.size:
            v = view[refl]
            n = normal[refl]
            r = v - 2.0 * _rowdot(v, n)[:, None] * n
            env = 0.06 + 0.22 * np.clip(r[:, 2], 0, 1) ** 2 + 0.08 * (np.abs(r[:, 0]) > 0.55)
            rgb[refl] = albedo[refl] * 0.6 + env[:, None].astype(np.float32) * np.float32(
                [0.85, 0.9, 1.0]
            )
        return rgb


@functools.cache
def _blas_controller():
    try:
        from threadpoolctl import ThreadpoolController
    except ImportError:  # pragma: no cover - installed with scikit-learn
        return None
    return ThreadpoolController()


@contextlib.contextmanager
def _one_blas_thread():
    """Run the block with one BLAS thread: the renderer's matrix products have an inner
    dimension of 3-5, where BLAS threads only add synchronisation (and stall badly when the
    cores are shared with other jobs)."""
    controller = _blas_controller()
    if controller is None:  # pragma: no cover
        yield
        return
    with controller.limit(limits=1, user_api="blas"):
        yield


def _matvec(a: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``a @ v`` (N,) for ``a`` (N, K) float32, ``v`` (K,), as a sum of scaled columns
    (faster than NumPy's matrix-vector path for small K, and free of BLAS threads)."""
    v = np.asarray(v, np.float32)
    out = a[:, 0] * v[0]
    for k in range(1, a.shape[1]):
        out += a[:, k] * v[k]
    return out


def _rowdot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise dot products (N,) of ``a`` and ``b`` (N, 3) float32."""
    out = a[:, 0] * b[:, 0]
    out += a[:, 1] * b[:, 1]
    out += a[:, 2] * b[:, 2]
    return out


def _row_norm(a: np.ndarray) -> np.ndarray:
    """Euclidean norms (N,) of the rows of ``a`` (N, 3)."""
    return np.sqrt(_rowdot(a, a))


def _hash3(cell: np.ndarray, seed: int) -> np.ndarray:
    """Integer hash (K,) uint32 of integer cells (K, 3)."""
    c = cell.astype(np.int64) & 0xFFFFFFFF
    h = (c[:, 0] * 0x8DA6B343) ^ (c[:, 1] * 0xD8163841) ^ (c[:, 2] * 0xCB1AB31F) ^ seed
    h &= 0xFFFFFFFF
    h ^= h >> 13
    h = (h * 0x5BD1E995) & 0xFFFFFFFF
    h ^= h >> 15
    return h.astype(np.uint32)
