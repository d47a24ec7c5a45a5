"""The navigation graph drawn like the paper's Fig. 4 (:func:`plot_graph`)."""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from rliac.errors import DataError
from rliac.formats.graph import DIRECTIONS, OPPOSITE, NavigationGraph

_CMAP = [f"C{k}" for k in range(10)]


def _rects(graph: NavigationGraph) -> list[tuple[str, list[float], bool]]:
    """(label, [x0, y0, x1, y1], is_corridor) of the rooms (and corridor) to draw."""
    out = []
    rooms = graph.meta.get("rooms") if isinstance(graph.meta, dict) else None
    if rooms:
        for r in rooms:
            out.append((str(r.get("name", r.get("sequence", ""))), list(r["rect"]), False))
        cor = graph.meta.get("corridor") or {}
        if "rect" in cor:
            out.append(("corridor", list(cor["rect"]), True))
        return out
    xy = np.array([r.centroid for r in graph.regions])
    span = float(np.ptp(xy, axis=0).max()) if len(xy) > 1 else 1.0
    margin = 0.05 * span + 0.1
    for lr in graph.learners:
        pts = np.array([r.centroid for r in graph.regions if r.learner == lr.id])
        if len(pts) == 0 or lr.corridor:
            continue
        lo, hi = pts.min(axis=0) - margin, pts.max(axis=0) + margin
        out.append((lr.name, [lo[0], lo[1], hi[0], hi[1]], False))
    return out


def _outputs(path: str | os.PathLike[str]) -> list[Path]:
    path = Path(path)
    if path.suffix.lower() in (".png", ".pdf"):
        return [path]
    return [path.with_name(path.name + ".png"), path.with_name(path.name + ".pdf")]


def _extent(xy: np.ndarray, rects: list) -> tuple[float, float, float, float, float, float]:
    """``(x0, x1, y0, y1, span, pad)`` of the drawing: nodes and rectangles, padded."""
    allx = [xy[:, 0].min(), xy[:, 0].max()] + [v for _, r, _ in rects for v in (r[0], r[2])]
    ally = [xy[:, 1].min(), xy[:, 1].max()] + [v for _, r, _ in rects for v in (r[1], r[3])]
    x0, x1, y0, y1 = min(allx), max(allx), min(ally), max(ally)
    span = max(x1 - x0, y1 - y0, 1e-6)
    pad = 0.04 * span
    return x0 - pad, x1 + pad, y0 - pad * 2.5, y1 + pad * 3, span, pad


def _draw_rooms(ax, rects: list, span: float) -> None:
    """Rooms as dashed rectangles named above (row 0) or below (row 1), the corridor
    dotted and shaded."""
    from matplotlib.patches import Rectangle

    for label, (rx0, ry0, rx1, ry1), is_cor in rects:
        ax.add_patch(
            Rectangle(
                (rx0, ry0),
                rx1 - rx0,
                ry1 - ry0,
                fill=is_cor,
                facecolor="0.95",
                edgecolor="0.55" if is_cor else "0.3",
                linestyle=":" if is_cor else "--",
                linewidth=1.0,
                zorder=0,
            )
        )
        if is_cor:
            at, style = (rx0 + 0.01 * span, ry1 - 0.01 * span), ("left", "top", 8, "0.4")
        elif (ry0 + ry1) / 2 >= 0:  # above the corridor: name above the room
            at, style = ((rx0 + rx1) / 2, ry1 + 0.006 * span), ("center", "bottom", 9, "0.15")
        else:
            at, style = ((rx0 + rx1) / 2, ry0 - 0.006 * span), ("center", "top", 9, "0.15")
        ha, va, size, colour = style
        ax.text(*at, label, ha=ha, va=va, fontsize=size, color=colour, zorder=1)


def _thumbnail_width(xy: np.ndarray, span: float, thumbnails) -> float:
    """Width (m) of the thumbnails: 0.7 of the median nearest-node distance, capped."""
    if not thumbnails:
        return 0.0
    nn = []
    for i in range(len(xy)):
        dd = np.hypot(*(xy - xy[i]).T)
        dd[i] = np.inf
        nn.append(dd.min())
    tw = float(np.median(nn)) * 0.7 if len(xy) > 1 else 0.2 * span
    return min(tw, 0.055 * span)


def _clipper(
    graph: NavigationGraph, xy: np.ndarray, thumbnails, tw: float
) -> Callable[[int, np.ndarray], np.ndarray]:
    """``clip(i, u)``: where the segment leaving node ``i`` along ``u`` leaves its
    thumbnail (the node itself without one)."""

    def box(i: int) -> tuple[float, float]:
        img = None if thumbnails is None else thumbnails.get(graph.regions[i].id)
        if img is None:
            return 0.0, 0.0
        h, w = np.asarray(img).shape[:2]
        return tw / 2, tw * h / w / 2

    def clip(i: int, u: np.ndarray) -> np.ndarray:
        hw, hh = box(i)
        if hw == 0:
            return xy[i]
        t = min(hw / abs(u[0]) if u[0] else np.inf, hh / abs(u[1]) if u[1] else np.inf)
        return xy[i] + t * u

    return clip


def _draw_moves(ax, graph: NavigationGraph, xy: np.ndarray, clip, thumbnails) -> None:
    """Moves as arrows, double-headed when the move back exists, doors between
    learners thicker and black."""
    learners = graph.learner_array()
    seen: set[tuple[int, int]] = set()
    for r in graph.regions:
        for d in DIRECTIONS:
            n = r.neighbours.get(d)
            if n is None:
                continue
            key = (min(r.id, n), max(r.id, n))
            if key in seen:
                continue
            seen.add(key)
            back = graph.regions[n].neighbours.get(OPPOSITE[d]) == r.id
            door = learners[r.id] != learners[n]
            v = xy[n] - xy[r.id]
            u = v / max(float(np.hypot(*v)), 1e-12)
            start, end = clip(r.id, u), clip(n, -u)
            if float((end - start) @ u) <= 0:  # thumbnails overlap: centre to centre
                start, end = xy[r.id], xy[n]
            ax.annotate(
                "",
                xy=end,
                xytext=start,
                arrowprops={
                    "arrowstyle": "<|-|>" if back else "-|>",
                    "color": "k" if door else "0.5",
                    "lw": 1.7 if door else 1.0,
                    "shrinkA": 2 if thumbnails else 5,
                    "shrinkB": 2 if thumbnails else 5,
                    "mutation_scale": 8,
                },
                zorder=2,
            )


def _draw_node(ax, i: int, r, xy, learners, corridor, img, tw: float) -> None:
    """Node ``i``: its thumbnail framed in its learner's colour, or a dot; its id."""
    from matplotlib.patches import Rectangle

    x, y = xy[i]
    if img is not None:
        img = np.asarray(img)
        h, w = img.shape[:2]
        th = tw * h / w
        extent = (x - tw / 2, x + tw / 2, y - th / 2, y + th / 2)
        ax.imshow(img, extent=extent, zorder=3, interpolation="bilinear")
        edge = "k" if corridor[i] else _CMAP[learners[i] % 10]
        frame = Rectangle((x - tw / 2, y - th / 2), tw, th, fill=False, edgecolor=edge)
        frame.set(linewidth=1.2, zorder=4)
        ax.add_patch(frame)
        ax.annotate(
            str(r.id),
            (x - tw / 2, y + th / 2),
            xytext=(1, -1),
            textcoords="offset points",
            ha="left",
            va="top",
            fontsize=6,
            color="0.1",
            bbox={"boxstyle": "square,pad=0.1", "fc": "w", "ec": "none", "alpha": 0.8},
            zorder=5,
        )
        return
    if corridor[i]:
        ax.plot([x], [y], "o", color="k", markersize=7, zorder=4)
    else:
        colour = _CMAP[learners[i] % 10]
        style = {"markersize": 8, "markeredgecolor": "k", "markeredgewidth": 0.5}
        ax.plot([x], [y], "o", color=colour, zorder=4, **style)
    ax.annotate(
        str(r.id),
        (x, y),
        xytext=(4, 4),
        textcoords="offset points",
        fontsize=7,
        color="0.1",
        zorder=5,
    )


def _draw_key(ax, graph: NavigationGraph, title: str, x0: float, y0: float, pad: float) -> None:
    """A 1 m scale bar, the legend and the title (variant, regions, learners)."""
    from matplotlib.lines import Line2D

    sx, sy = x0 + pad * 0.5, y0 + pad * 0.5
    ax.plot([sx, sx + 1.0], [sy, sy], color="k", lw=2)
    ax.annotate(
        "1 m",
        (sx + 0.5, sy),
        xytext=(0, 4),
        textcoords="offset points",
        ha="center",
        va="bottom",
        fontsize=8,
    )
    handles = [
        Line2D([], [], marker="o", ls="", color="C0", markeredgecolor="k", label="room region"),
        Line2D([], [], marker="o", ls="", color="k", label="corridor region"),
        Line2D([], [], color="0.5", lw=1.0, label="move"),
        Line2D([], [], color="k", lw=1.7, label="door (between learners)"),
    ]
    ax.legend(handles=handles, loc="upper right", fontsize=8, frameon=True, ncols=4)
    n_cor = int(graph.corridor_array().sum())
    sub = f"{graph.n_regions()} regions ({n_cor} corridor), {len(graph.learners)} learners"
    if graph.variant:
        sub = f"{graph.variant} corridor: " + sub
    ax.set_title(f"{title}\n{sub}", fontsize=11)


def plot_graph(
    graph: NavigationGraph,
    path: str | os.PathLike[str],
    title: str,
    thumbnails: Mapping[int, np.ndarray] | None = None,
) -> list[Path]:
    """Draw the navigation graph like the paper's Fig. 4.

    Room regions are coloured dots (or image thumbnails), corridor regions black dots,
    rooms dashed rectangles, moves arrows (double-headed when the move back exists;
    doors between learners thicker and black), region ids next to the nodes.

    Parameters
    ----------
    graph : NavigationGraph
        Every region needs a centroid.
    path : path-like
        Output file; without a ``.png``/``.pdf`` suffix both ``<path>.png`` and
        ``<path>.pdf`` are written.
    title : str
    thumbnails : mapping, optional
        ``region id -> (H, W, 3)`` RGB array (uint8 or float in [0, 1]) drawn at the node.

    Returns
    -------
    list of Path
        The files written (atomically).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from rliac.plotting import save_figure

    if any(r.centroid is None for r in graph.regions):
        raise DataError("navigation graph: cannot draw regions without centroids")
    outputs = _outputs(path)
    xy = np.array([r.centroid for r in graph.regions], dtype=np.float64)
    rects = _rects(graph)
    x0, x1, y0, y1, span, pad = _extent(xy, rects)
    width_in = 11.0
    height_in = float(np.clip(width_in * (y1 - y0) / max(x1 - x0, 1e-6) + 0.8, 3.0, 14.0))
    fig = Figure(figsize=(width_in, height_in))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ax.set_aspect("equal")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_axis_off()
    _draw_rooms(ax, rects, span)
    tw = _thumbnail_width(xy, span, thumbnails)
    _draw_moves(ax, graph, xy, _clipper(graph, xy, thumbnails, tw), thumbnails)
    learners, corridor = graph.learner_array(), graph.corridor_array()
    for i, r in enumerate(graph.regions):
        img = None if thumbnails is None else thumbnails.get(r.id)
        _draw_node(ax, i, r, xy, learners, corridor, img, tw)
    ax.set_xlim(x0, x1)  # re-applied: imshow resets them
    ax.set_ylim(y0, y1)
    _draw_key(ax, graph, title, x0, y0, pad)
    fig.tight_layout()
    # atomically, without creation dates: the same graph gives the same bytes
    save_figure(fig, outputs, dpi=150)
    return outputs
