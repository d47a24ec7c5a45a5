"""How far an estimated camera trajectory is from the ground truth, and a top-view plot.

Both trajectories are camera-to-world poses, (N, 4, 4) float64 in metres, frame ``i``
of one matching frame ``i`` of the other (:mod:`rliac.formats.trajectory`).

Measures
--------
ATE (absolute trajectory error)
    RMS distance between the estimated and true camera centres, ``sqrt(mean_i
    |c_est_i - c_true_i|^2)`` (m).  ``ate_rmse_m`` compares them as they are (the
    odometry and the synthetic ground truth share their world frame, the first
    camera); ``ate_aligned_rmse_m`` after the rigid motion (rotation and
    translation, no scale) that best superposes the estimated centres on the true ones
    (Umeyama, 1991), which discounts an error of the first steps carried along the
    whole trajectory.
RPE (relative pose error)
    For each pair of frames ``delta`` apart, the error ``E_i = (T_i^-1 T_{i+d})^-1
    (G_i^-1 G_{i+d})`` of the estimated relative motion against the true one.
    ``rpe_trans_m`` is the RMS of ``|t(E_i)|`` (m per ``delta`` frames),
    ``rpe_rot_deg`` the RMS of the rotation angle of ``E_i`` (degrees per ``delta``
    frames): the drift per frame for ``delta = 1``.
Orientation error
    ``rot_max_deg``, the largest angle of ``R_est_i^T R_true_i`` over the frames.

QC table
--------
:func:`write_qc_table` writes one row per sequence, tab-separated with a header::

    sequence  frames  ate_rmse_m  ate_aligned_rmse_m  rpe_trans_m  rpe_rot_deg  failed  recovered

``failed`` and ``recovered`` count the odometry steps of
:class:`rliac.perception.odometry.OdometryResult`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from rliac.atomic import atomic_path, write_text
from rliac.perception.odometry import ground_plane_poses

__all__ = [
    "QC_COLUMNS",
    "TOP_VIEWS_TITLE",
    "TopView",
    "TrajectoryErrors",
    "absolute_trajectory_error",
    "plot_top_view",
    "plot_top_views",
    "qc_row",
    "relative_pose_error",
    "trajectory_errors",
    "truth_ground_plane",
    "umeyama_alignment",
    "write_qc_table",
]

QC_COLUMNS = (
    "sequence",
    "frames",
    "ate_rmse_m",
    "ate_aligned_rmse_m",
    "rpe_trans_m",
    "rpe_rot_deg",
    "failed",
    "recovered",
)

PathLike = str | os.PathLike[str]


def _poses(poses: np.ndarray, name: str) -> np.ndarray:
    poses = np.asarray(poses, dtype=np.float64)
    if poses.ndim != 3 or poses.shape[1:] != (4, 4):
        raise ValueError(f"{name} must have shape (N, 4, 4), got {poses.shape}")
    return poses


def _centres(x: np.ndarray, name: str) -> np.ndarray:
    """(N, 3) positions from (N, 4, 4) poses or (N, 3) positions."""
    x = np.asarray(x, dtype=np.float64)
    if x.ndim == 3 and x.shape[1:] == (4, 4):
        return x[:, :3, 3]
    if x.ndim == 2 and x.shape[1] == 3:
        return x
    raise ValueError(f"{name} must have shape (N, 4, 4) or (N, 3), got {x.shape}")


def _angle_deg(R: np.ndarray) -> np.ndarray:
    """Rotation angles (...,) in degrees of rotation matrices (..., 3, 3)."""
    cos = (np.trace(R, axis1=-2, axis2=-1) - 1.0) / 2.0
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def umeyama_alignment(
    source: np.ndarray, target: np.ndarray, *, with_scale: bool = False
) -> tuple[np.ndarray, np.ndarray, float]:
    """Similarity (or rigid) transform that best maps ``source`` points onto ``target``.

    Minimises ``sum_i |target_i - (s R source_i + t)|^2`` (Umeyama, 1991).

    Parameters
    ----------
    source, target : np.ndarray
        (N, 3) float64 points, N >= 1.
    with_scale : bool
        Also estimate the scale ``s`` (else ``s = 1``).

    Returns
    -------
    R : np.ndarray
        (3, 3) float64 rotation (det +1).
    t : np.ndarray
        (3,) float64 translation (m).
    s : float
        Scale.
    """
    src = np.asarray(source, dtype=np.float64)
    dst = np.asarray(target, dtype=np.float64)
    if src.shape != dst.shape or src.ndim != 2 or src.shape[1] != 3 or len(src) == 0:
        raise ValueError(
            f"source and target must be matching (N, 3), got {src.shape} and {dst.shape}"
        )
    mu_s, mu_d = src.mean(axis=0), dst.mean(axis=0)
    xs, xd = src - mu_s, dst - mu_d
    cov = xd.T @ xs / len(src)
    u, d, vt = np.linalg.svd(cov)
    sign = np.eye(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        sign[2, 2] = -1.0
    R = u @ sign @ vt
    var_s = float(np.mean(np.sum(xs * xs, axis=1)))
    s = float(np.trace(np.diag(d) @ sign) / var_s) if with_scale and var_s > 0 else 1.0
    t = mu_d - s * R @ mu_s
    return R, t, s


def absolute_trajectory_error(estimated: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    """ATE of camera centres, as they are and after rigid alignment.

    Parameters
    ----------
    estimated, truth : np.ndarray
        (N, 4, 4) camera-to-world poses or (N, 3) camera centres (m).

    Returns
    -------
    ate_rmse_m : float
        RMS centre distance (m).
    ate_aligned_rmse_m : float
        The same after the best rigid alignment of ``estimated`` onto ``truth`` (m).
    """
    est = _centres(estimated, "estimated")
    gt = _centres(truth, "truth")
    if est.shape != gt.shape:
        raise ValueError(f"estimated has {len(est)} frames but truth has {len(gt)}")
    if len(est) == 0:
        raise ValueError("trajectories are empty")
    raw = float(np.sqrt(np.mean(np.sum((est - gt) ** 2, axis=1))))
    R, t, _ = umeyama_alignment(est, gt)
    aligned = est @ R.T + t
    return raw, float(np.sqrt(np.mean(np.sum((aligned - gt) ** 2, axis=1))))


def relative_pose_error(
    estimated: np.ndarray, truth: np.ndarray, *, delta: int = 1
) -> tuple[float, float]:
    """RMS relative pose error over frame pairs ``delta`` apart.

    Parameters
    ----------
    estimated, truth : np.ndarray
        (N, 4, 4) camera-to-world poses.
    delta : int
        Frame spacing of the pairs (>= 1).

    Returns
    -------
    rpe_trans_m : float
        RMS translation error (m per ``delta`` frames); 0 with fewer than two frames.
    rpe_rot_deg : float
        RMS rotation error (degrees per ``delta`` frames).
    """
    est = _poses(estimated, "estimated")
    gt = _poses(truth, "truth")
    if est.shape != gt.shape:
        raise ValueError(f"estimated has {len(est)} frames but truth has {len(gt)}")
    if delta < 1:
        raise ValueError(f"delta must be >= 1, got {delta}")
    if len(est) <= delta:
        return 0.0, 0.0
    rel_e = np.linalg.inv(est[:-delta]) @ est[delta:]
    rel_g = np.linalg.inv(gt[:-delta]) @ gt[delta:]
    err = np.linalg.inv(rel_e) @ rel_g
    trans = np.linalg.norm(err[:, :3, 3], axis=1)
    rot = _angle_deg(err[:, :3, :3])
    return float(np.sqrt(np.mean(trans**2))), float(np.sqrt(np.mean(rot**2)))


@dataclass(frozen=True)
class TrajectoryErrors:
    """Errors of one estimated trajectory (see the module docstring).

    Attributes
    ----------
    frames : int
    ate_rmse_m, ate_aligned_rmse_m : float
        Absolute trajectory errors (m).
    rpe_trans_m : float
        RMS translation drift per frame (m).
    rpe_rot_deg : float
        RMS rotation drift per frame (degrees).
    rot_max_deg : float
        Largest absolute orientation error (degrees).
    """

    frames: int
    ate_rmse_m: float
    ate_aligned_rmse_m: float
    rpe_trans_m: float
    rpe_rot_deg: float
    rot_max_deg: float

    def as_dict(self) -> dict[str, float | int]:
        return asdict(self)


def trajectory_errors(estimated: np.ndarray, truth: np.ndarray) -> TrajectoryErrors:
    """All measures of the module docstring for (N, 4, 4) camera-to-world poses."""
    est = _poses(estimated, "estimated")
    gt = _poses(truth, "truth")
    ate, ate_aligned = absolute_trajectory_error(est, gt)
    rpe_t, rpe_r = relative_pose_error(est, gt)
    rot = _angle_deg(np.swapaxes(est[:, :3, :3], 1, 2) @ gt[:, :3, :3])
    return TrajectoryErrors(len(est), ate, ate_aligned, rpe_t, rpe_r, float(rot.max()))


def truth_ground_plane(truth: np.ndarray, world_from_first_camera: np.ndarray) -> np.ndarray:
    """True ground-plane poses (N, 3) ``(x_m, y_m, theta_rad)`` of a synthetic sequence.

    Parameters
    ----------
    truth : np.ndarray
        (N, 4, 4) true camera-to-world poses in the first camera's frame (the TUM file
        of :func:`rliac.formats.groundtruth.poses_path`).
    world_from_first_camera : np.ndarray
        (4, 4) first camera in the gravity-aligned room frame (z up), from the info file.

    Returns
    -------
    np.ndarray
        (N, 3) float64 in the convention of
        :func:`rliac.perception.odometry.ground_plane_poses` (origin below the first
        camera, x along its heading), so directly comparable with it.
    """
    W0 = np.asarray(world_from_first_camera, dtype=np.float64)
    if W0.shape != (4, 4):
        raise ValueError(f"world_from_first_camera must be (4, 4), got {W0.shape}")
    return ground_plane_poses(W0 @ _poses(truth, "truth"), up=(0.0, 0.0, 1.0))


def qc_row(
    sequence: str, estimated: np.ndarray, truth: np.ndarray, result: Any | None = None
) -> dict[str, Any]:
    """One QC table row; ``result`` (an ``OdometryResult``) gives the step counts."""
    e = trajectory_errors(estimated, truth)
    return {
        "sequence": sequence,
        "frames": e.frames,
        "ate_rmse_m": e.ate_rmse_m,
        "ate_aligned_rmse_m": e.ate_aligned_rmse_m,
        "rpe_trans_m": e.rpe_trans_m,
        "rpe_rot_deg": e.rpe_rot_deg,
        "failed": int(result.n_failed) if result is not None else 0,
        "recovered": int(result.n_recovered) if result is not None else 0,
    }


def _cell(value: Any, column: str) -> str:
    if column == "sequence":
        text = str(value)
        if any(c in text for c in "\t\n\r"):
            raise ValueError(f"sequence name {text!r} contains a tab or newline")
        return text
    if column in ("frames", "failed", "recovered"):
        if isinstance(value, bool) or not isinstance(value, int | np.integer):
            raise ValueError(f"{column} must be an integer, got {value!r}")
        return str(int(value))
    value = float(value)
    return repr(value) if math.isfinite(value) else "nan"


def write_qc_table(rows: Iterable[Mapping[str, Any]], path: PathLike) -> None:
    """Write the odometry QC table atomically (columns :data:`QC_COLUMNS`).

    Parameters
    ----------
    rows : iterable of mapping
        One mapping per sequence with (at least) the keys of :data:`QC_COLUMNS`, e.g.
        from :func:`qc_row`.  Floats are written in shortest round-trip form.
    path : path
        Destination ``.tsv``.

    Raises
    ------
    ValueError
        If a row lacks a column or has a value of the wrong type.
    """
    lines = ["\t".join(QC_COLUMNS)]
    for i, row in enumerate(rows):
        missing = [c for c in QC_COLUMNS if c not in row]
        if missing:
            raise ValueError(f"QC row {i + 1} lacks {', '.join(missing)}")
        lines.append("\t".join(_cell(row[c], c) for c in QC_COLUMNS))
    write_text(path, "\n".join(lines) + "\n")


@dataclass(frozen=True)
class TopView:
    """One panel of :func:`plot_top_views`: a sequence's ground-plane trajectories.

    Attributes
    ----------
    title : str
        Panel title (the sequence name).
    estimated_xytheta : np.ndarray
        (N, 3) ``(x_m, y_m, theta_rad)`` of the estimate, N >= 1.
    truth_xytheta : np.ndarray or None
        (M, 3) the same for the ground truth, if any
        (:func:`truth_ground_plane`).
    """

    title: str
    estimated_xytheta: np.ndarray
    truth_xytheta: np.ndarray | None = None


def _xytheta(x: np.ndarray, name: str) -> np.ndarray:
    x = np.asarray(x, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] != 3 or len(x) == 0:
        raise ValueError(f"{name} must be (N, 3) with N >= 1, got {x.shape}")
    return x


def _draw_top_view(ax, view: TopView, arrows: int) -> None:
    """Draw one :class:`TopView` on the axes ``ax``."""
    est = _xytheta(view.estimated_xytheta, "estimated_xytheta")
    truth = None if view.truth_xytheta is None else _xytheta(view.truth_xytheta, "truth_xytheta")
    ax.plot(est[:, 0], est[:, 1], "-", color="C0", label="odometry")
    if truth is not None:
        ax.plot(truth[:, 0], truth[:, 1], "--", color="k", lw=1, label="truth")
    ax.plot(est[0, 0], est[0, 1], "o", color="C0")
    if arrows > 0:
        tracks = [(est, "C0")] + ([] if truth is None else [(truth, "k")])
        extent = max(float(np.ptp(xyt[:, :2], axis=0).max()) for xyt, _ in tracks)
        length = max(0.05, 0.08 * extent)
        for xyt, colour in tracks:
            sel = xyt[:: max(1, math.ceil(len(xyt) / arrows))]
            ax.quiver(
                sel[:, 0],
                sel[:, 1],
                np.cos(sel[:, 2]),
                np.sin(sel[:, 2]),
                color=colour,
                angles="xy",
                scale_units="xy",
                scale=1.0 / length,
                width=0.004,
                alpha=0.8,
            )
    ax.set_title(view.title)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)


TOP_VIEWS_TITLE = "Robot trajectories on the ground plane (top view)"
"""Figure title of :func:`plot_top_views` (the QC figure ``qc/trajectories.png``)."""


def plot_top_views(
    views: Sequence[TopView],
    path: PathLike,
    title: str | None = TOP_VIEWS_TITLE,
    *,
    arrows: int = 0,
) -> None:
    """Top views of ground-plane trajectories, one panel per sequence, as a PNG.

    Each panel shows the estimate (solid, a circle at its start) and the ground truth
    (dashed), if any; up to 4 panels per row.

    Parameters
    ----------
    views : sequence of TopView
        The panels, in order (at least one).
    path : path
        Destination ``.png``, written atomically.
    title : str or None
        Figure title (none if None).
    arrows : int
        About this many heading arrows per trajectory (every ``ceil(N / arrows)``
        frames); 0 for none.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    n = len(views)
    if n == 0:
        raise ValueError("no trajectories to draw")
    cols = min(n, 4)
    nrows = (n + cols - 1) // cols
    fig = Figure(figsize=(4 * cols, 4 * nrows))
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, cols, squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    for ax, view in zip(axes.flat, views, strict=False):
        _draw_top_view(ax, view, arrows)
    axes.flat[0].legend(loc="best", fontsize=8)
    if title is not None:
        fig.suptitle(title)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=100)


def plot_top_view(
    estimated_xytheta: np.ndarray,
    truth_xytheta: np.ndarray | None,
    path: PathLike,
    title: str,
    *,
    arrows: int = 15,
) -> None:
    """Top view of one sequence's trajectories with heading arrows, as a PNG: the
    one-panel :func:`plot_top_views` titled ``title``.

    Parameters
    ----------
    estimated_xytheta : np.ndarray
        (N, 3) ``(x_m, y_m, theta_rad)`` of the estimate.
    truth_xytheta : np.ndarray or None
        (M, 3) the same for the ground truth, if any.
    path : path
        Destination ``.png``, written atomically.
    title : str
        Figure title.
    arrows : int
        About this many heading arrows per trajectory (every ``ceil(N / arrows)``
        frames).
    """
    plot_top_views([TopView(title, estimated_xytheta, truth_xytheta)], path, None, arrows=arrows)
