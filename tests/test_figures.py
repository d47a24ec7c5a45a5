"""The result figures (Figs. 6-9) and the figure writer: files, drawn curves, styles,
reproducibility, errors."""

from __future__ import annotations

import matplotlib as mpl
import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

from rliac.analysis import figures as F
from rliac.analysis.runs import error_vs_frames, error_vs_time, load_runs
from rliac.errors import DataError
from rliac.plotting import save_figure
from tests.fake_runs import ROOMS, write_fake_sweep

HORIZON, GRID, SEEDS = 300.0, 10.0, 3
STRATEGIES = ["rnd", "iac", "rliac_backward", "rliac_time_aware"]
MOTIVATIONS = ["progress", "error", "novelty", "uncertainty"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    combos = {}
    for graph in ("short", "long"):
        combos[(graph, "rnd", "progress")] = {"speed": 0.5}
        combos[(graph, "rliac_backward", "progress")] = {"speed": 2.0}
        combos[(graph, "rliac_time_aware", "progress")] = {"speed": 3.0}
        combos[(graph, "rliac_backward", "error")] = {"speed": 1.0}
        combos[(graph, "rliac_backward", "novelty")] = {"speed": 1.0, "corridor_share": 0.5}
    combos[("short", "iac", "progress")] = {"speed": 0.7}  # iac only on the short graph
    root = tmp_path_factory.mktemp("sweep")
    return load_runs(write_fake_sweep(root, combos, seeds=SEEDS, horizon_s=HORIZON))


def _tables(runs, graph, strategy, motivation="progress"):
    return [t for k, t in runs.items() if k.combo == (graph, strategy, motivation)]


def _mean_std(values):
    stack = np.vstack(values)
    return stack.mean(axis=0), stack.std(axis=0, ddof=1)


def _outputs(tmp_path, name):
    return [tmp_path / f"{name}.png", tmp_path / f"{name}.pdf"]


def _check_files(paths):
    png, pdf = paths
    with Image.open(png) as im:
        im.load()
        assert im.format == "PNG" and im.width >= 1000
    data = pdf.read_bytes()
    assert data.startswith(b"%PDF") and data.rstrip().endswith(b"%%EOF")
    assert b"CreationDate" not in data
    assert [p.name for p in png.parent.iterdir() if p.name.startswith(".")] == []


def _lines(fig):
    return {line.get_label(): line for ax in fig.axes for line in ax.get_lines()}


# -- save_figure -----------------------------------------------------------------------


def _simple_figure(text="a line"):
    fig = Figure(figsize=(4, 3))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.plot([0, 1, 2], [1.0, 0.5, 0.7], label=text)
    ax.set_title(text)
    return fig


def test_save_figure_formats_and_bytes(tmp_path):
    fig = _simple_figure()
    a = save_figure(fig, [tmp_path / "a.png", tmp_path / "a.pdf", tmp_path / "a.svg"])
    b = save_figure(fig, [tmp_path / "b.png", tmp_path / "b.pdf", tmp_path / "b.svg"], dpi=150)
    assert a == [tmp_path / "a.png", tmp_path / "a.pdf", tmp_path / "a.svg"]
    with Image.open(a[0]) as im:
        assert im.format == "PNG" and im.size == (600, 450)  # 4 x 3 in at 150 dpi
    assert a[1].read_bytes().startswith(b"%PDF")
    svg = a[2].read_text()
    assert svg.startswith("<?xml") and "<dc:date>" not in svg
    # the same figure, the same bytes, in every format (SVG ids included)
    for x, y in zip(a, b, strict=True):
        assert x.read_bytes() == y.read_bytes(), x.suffix
    # upper-case suffixes name the same formats; the figure was not closed
    (c,) = save_figure(fig, [tmp_path / "c.PNG"])
    assert c.read_bytes() == a[0].read_bytes()


def test_save_figure_bad_suffix_writes_nothing(tmp_path):
    fig = _simple_figure()
    with pytest.raises(ValueError, match=r"x\.jpg.*\.png, \.pdf, \.svg"):
        save_figure(fig, [tmp_path / "ok.png", tmp_path / "x.jpg"])
    with pytest.raises(ValueError, match="without suffix"):
        save_figure(fig, [tmp_path / "noext"])
    assert list(tmp_path.iterdir()) == []


def test_save_figure_failure_leaves_no_partial_file(tmp_path):
    # a bad math expression fails while the figure is drawn, after a PDF file is opened
    fig = _simple_figure(r"$\notacommand{x}$")
    raw = tmp_path / "raw"
    raw.mkdir()
    with pytest.raises(ValueError):
        fig.savefig(raw / "x.pdf")
    assert (raw / "x.pdf").exists()  # a plain savefig leaves a partial file behind
    out = tmp_path / "out"
    out.mkdir()
    (out / "fig.pdf").write_bytes(b"old")
    for name in ("fig.pdf", "new.pdf", "new.png"):
        with pytest.raises(ValueError):
            save_figure(fig, [out / name])
    assert sorted(p.name for p in out.iterdir()) == ["fig.pdf"]
    assert (out / "fig.pdf").read_bytes() == b"old"


# -- Fig. 7 ------------------------------------------------------------------------------


def test_error_vs_time(runs, tmp_path):
    rc = dict(mpl.rcParams)
    curves = F.plot_error_vs_time(
        runs, STRATEGIES, ["short", "long"], HORIZON, GRID, _outputs(tmp_path, "fig7")
    )
    _check_files(_outputs(tmp_path, "fig7"))
    grid = np.arange(0, HORIZON + 1, GRID)
    assert list(curves) == ["short", "long"]
    # in the order asked for; iac has no runs on the long graph
    assert list(curves["short"]) == [
        "RND",
        "IAC",
        "RL-IAC backward",
        "RL-IAC time-aware (ours)",
    ]
    assert list(curves["long"]) == ["RND", "RL-IAC backward", "RL-IAC time-aware (ours)"]
    for graph, strategy, label in [
        ("short", "rnd", "RND"),
        ("short", "iac", "IAC"),
        ("long", "rliac_time_aware", "RL-IAC time-aware (ours)"),
    ]:
        c = curves[graph][label]
        mean, std = _mean_std([error_vs_time(t, grid) for t in _tables(runs, graph, strategy)])
        np.testing.assert_array_equal(c.x, grid)
        np.testing.assert_allclose(c.mean, mean)
        np.testing.assert_allclose(c.std, std)
        assert c.n == SEEDS and c.mean[0] == 1.0
    # the faster fake strategy is drawn lower at the end
    assert curves["short"]["RL-IAC time-aware (ours)"].mean[-1] < curves["short"]["RND"].mean[-1]
    assert dict(mpl.rcParams) == rc  # no global state changed


def test_error_vs_time_figure_style(runs):
    fig, curves = F.error_vs_time_figure(runs, STRATEGIES, ["short", "long"], HORIZON, GRID)
    left, right = fig.axes[:2]
    assert left.get_title() == "(a) short corridor" and right.get_title() == "(b) long corridor"
    assert left.get_shared_y_axes().joined(left, right)
    assert left.get_xlabel() == "simulated time (s)"
    assert left.get_ylabel() == "overall error (1 − F1)"
    assert left.get_ylim()[1] == pytest.approx(1.02)
    for ax, graph in [(left, "short"), (right, "long")]:
        lines = {line.get_label(): line for line in ax.get_lines()}
        assert list(lines) == list(curves[graph])
        for label, line in lines.items():
            # the drawn line is the returned curve
            np.testing.assert_allclose(line.get_ydata(), curves[graph][label].mean)
            assert line.get_linestyle() == ("--" if "(ours)" in label else "-"), label
    # the legend names every strategy drawn, with the paper's names
    (legend,) = fig.legends
    assert [t.get_text() for t in legend.get_texts()] == list(curves["short"])
    assert all(t.get_fontsize() >= 9 for t in legend.get_texts())
    assert all(lab.get_fontsize() >= 9 for lab in left.get_xticklabels())
    assert 10 <= fig.get_figwidth() <= 11


def test_figures_byte_identical(runs, tmp_path):
    calls = {
        "fig6": lambda out: F.plot_error_per_room(runs, ("short", "rnd", "progress"), out),
        "fig7": lambda out: F.plot_error_vs_time(runs, STRATEGIES, ["short"], HORIZON, GRID, out),
        "fig8": lambda out: F.plot_error_vs_frames(runs, STRATEGIES, ["short", "long"], out),
        "fig9": lambda out: F.plot_motivations(
            runs, "rliac_backward", MOTIVATIONS, ["short", "long"], HORIZON, GRID, out
        ),
    }
    for name, call in calls.items():
        first, second = _outputs(tmp_path / "1", name), _outputs(tmp_path / "2", name)
        call(first)
        call(second)
        for a, b in zip(first, second, strict=True):
            assert a.read_bytes() == b.read_bytes(), a.name


# -- Fig. 8 ------------------------------------------------------------------------------


def test_error_vs_frames(runs, tmp_path):
    curves = F.plot_error_vs_frames(runs, STRATEGIES, ["short", "long"], _outputs(tmp_path, "fig8"))
    _check_files(_outputs(tmp_path, "fig8"))
    for graph, strategy, label in [
        ("short", "rnd", "RND"),
        ("long", "rliac_backward", "RL-IAC backward"),
    ]:
        tables = _tables(runs, graph, strategy)
        reach = min(int(t["frames"].iloc[-1]) for t in tables)
        assert reach < max(int(t["frames"].iloc[-1]) for t in tables)  # seeds differ
        grid = np.arange(reach + 1)
        mean, std = _mean_std([error_vs_frames(t, grid) for t in tables])
        c = curves[graph][label]
        np.testing.assert_array_equal(c.x, grid)  # only where every seed is defined
        np.testing.assert_allclose(c.mean, mean)
        np.testing.assert_allclose(c.std, std)
        assert not np.isnan(c.mean).any() and c.n == SEEDS
    fig, _ = F.error_vs_frames_figure(runs, STRATEGIES, ["short"])
    assert fig.axes[0].get_xlabel() == "frames learnt"
    assert _lines(fig)["RL-IAC time-aware (ours)"].get_linestyle() == "--"


def test_strategy_colours_consistent(runs):
    fig7, _ = F.error_vs_time_figure(runs, STRATEGIES, ["short", "long"], HORIZON, GRID)
    fig8, _ = F.error_vs_frames_figure(runs, list(reversed(STRATEGIES)), ["short"])
    l7, l8 = _lines(fig7), _lines(fig8)
    assert set(l7) == set(l8)
    for label in l7:
        assert l7[label].get_color() == l8[label].get_color(), label
    assert len({line.get_color() for line in l7.values()}) == len(l7)
    # the same strategy in both panels, the same colour
    for ax in fig7.axes[:2]:
        for line in ax.get_lines():
            assert line.get_color() == l7[line.get_label()].get_color()


# -- Fig. 6 ------------------------------------------------------------------------------


def test_error_per_room(runs, tmp_path):
    combo = ("short", "rliac_backward", "progress")
    curves = F.plot_error_per_room(runs, combo, _outputs(tmp_path, "fig6"))
    _check_files(_outputs(tmp_path, "fig6"))
    assert list(curves) == ROOMS  # not the corridor
    tables = _tables(runs, *combo)
    for room, c in curves.items():
        reach = min(int(t[f"frames_{room}"].iloc[-1]) for t in tables)
        grid = np.arange(reach + 1)
        values = [
            error_vs_frames(t, grid, column=f"error_{room}", frames=f"frames_{room}")
            for t in tables
        ]
        mean, std = _mean_std(values)
        np.testing.assert_array_equal(c.x, grid)
        np.testing.assert_allclose(c.mean, mean)
        np.testing.assert_allclose(c.std, std)
    # the fake rooms learn at different rates: the fastest is lowest after 10 frames
    assert curves["room1_1"].mean[10] < curves["room3_1"].mean[10]
    fig, _ = F.error_per_room_figure(runs, combo)
    (ax,) = fig.axes
    assert "frames learnt in that room" in ax.get_title().lower()
    assert ax.get_xlabel() == "frames learnt in the room"


def test_error_per_room_skips_rooms_not_learnt(runs):
    combo = ("short", "rnd", "progress")
    edited = dict(runs)
    key = next(k for k in runs if k.combo == combo)
    table = runs[key].copy()
    table["frames_room2_1"] = 0  # this seed never learnt in room2_1
    edited[key] = table
    fig, curves = F.error_per_room_figure(edited, combo)
    assert list(curves) == ["room1_1", "room3_1"]
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert any("room2_1" in t for t in texts)


# -- Fig. 9 ------------------------------------------------------------------------------


def test_motivations(runs, tmp_path):
    out = _outputs(tmp_path, "fig9")
    curves = F.plot_motivations(
        runs, "rliac_backward", MOTIVATIONS, ["short", "long"], HORIZON, GRID, out
    )
    _check_files(out)
    # uncertainty has no runs: skipped
    assert list(curves["short"]) == ["progress", "error", "novelty"]
    grid = np.arange(0, HORIZON + 1, GRID)
    mean, _ = _mean_std(
        [error_vs_time(t, grid) for t in _tables(runs, "long", "rliac_backward", "novelty")]
    )
    np.testing.assert_allclose(curves["long"]["novelty"].mean, mean)
    # the progress curve is RL-IAC backward's curve of Fig. 7
    fig7 = F.plot_error_vs_time(
        runs, ["rliac_backward"], ["short"], HORIZON, GRID, _outputs(tmp_path, "f7")
    )
    np.testing.assert_allclose(
        curves["short"]["progress"].mean, fig7["short"]["RL-IAC backward"].mean
    )
    fig, _ = F.motivations_figure(runs, "rliac_backward", MOTIVATIONS, ["short", "long"], 300, 10)
    left, right = fig.axes[:2]
    assert [left.get_title(), right.get_title()] == ["(a) short corridor", "(b) long corridor"]
    colours = [{ln.get_label(): ln.get_color() for ln in ax.get_lines()} for ax in (left, right)]
    assert colours[0] == colours[1] and len(set(colours[0].values())) == 3
    assert all(ln.get_linestyle() == "-" for ln in left.get_lines())  # the paper's strategy


# -- errors ------------------------------------------------------------------------------


def test_missing_runs_raise_data_error(runs, tmp_path):
    out = _outputs(tmp_path, "x")
    no_backward = {k: t for k, t in runs.items() if k.strategy != "rliac_backward"}
    with pytest.raises(DataError, match="Fig. 9.*rliac_backward"):
        F.plot_motivations(no_backward, "rliac_backward", MOTIVATIONS, ["short"], 300, 10, out)
    with pytest.raises(DataError, match="Fig. 6.*long/iac/progress"):
        F.plot_error_per_room(runs, ("long", "iac", "progress"), out)
    with pytest.raises(DataError, match="Fig. 7.*'medium'.*rnd, iac"):
        F.plot_error_vs_time(runs, ["rnd", "iac"], ["short", "medium"], 300, 10, out)
    with pytest.raises(DataError, match="Fig. 8.*'short'.*rliac_forward"):
        F.plot_error_vs_frames(runs, ["rliac_forward"], ["short"], out)
    # a run that stops before the horizon is not extended silently
    with pytest.raises(DataError, match=r"short/rnd/progress/seed0 ends at .* before the horizon"):
        F.plot_error_vs_time(runs, ["rnd"], ["short"], 10 * HORIZON, 10, out)
    assert list(tmp_path.iterdir()) == []  # nothing written


# -- the runs a figure reads ---------------------------------------------------------------


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    """Every run of a default sweep (2 seeds, 300 s), and a third seed of each."""
    import rliac.config as rc
    from rliac.analysis.runs import sweep_runs

    cfg = rc.validate_config(
        {"experiment": "x", "simulation": {"seeds": 2, "time_budget_s": HORIZON}}
    )
    sim, res = cfg["simulation"], cfg["results"]
    combos = sorted({key.combo for key in sweep_runs(sim)})
    speeds = {combo: {"speed": 0.5 + 0.25 * i} for i, combo in enumerate(combos)}
    root = tmp_path_factory.mktemp("full_sweep")
    return sim, res, write_fake_sweep(root, speeds, seeds=3, horizon_s=HORIZON)


@pytest.mark.parametrize("fig", ["fig6", "fig7", "fig8", "fig9"])
def test_a_figure_reads_only_the_runs_chosen_for_it(sweep, tmp_path, fig):
    """Given every run table of a folder (as `rliac results figN --runs DIR` gives), the
    figure job draws exactly what it draws from the runs figure_runs chooses (the rule's
    inputs): the other strategies' and motivations' runs, a seed beyond
    simulation.seeds and a file that is not a run table are not read."""
    from rliac.analysis.jobs import figure_job
    from rliac.analysis.runs import figure_runs, parse_run_path

    sim, res, paths = sweep
    chosen = set(figure_runs(fig, sim, res))
    own = [p for p in paths if parse_run_path(p) in chosen]
    assert len(own) == len(chosen) and len(own) < len(paths)
    broken = tmp_path / "runs" / "short" / "rnd" / "progress" / "seed7.tsv"
    broken.parent.mkdir(parents=True)
    broken.write_text("not a run table\n")
    alone, given_all = _outputs(tmp_path / "a", fig), _outputs(tmp_path / "b", fig)
    for out in (alone, given_all):
        out[0].parent.mkdir()
    figure_job(fig, own, sim, res, alone)
    figure_job(fig, [*paths, broken], sim, res, given_all)
    for a, b in zip(alone, given_all, strict=True):
        assert a.read_bytes() == b.read_bytes(), b.name
    # the third seed is drawn once the sweep has three: the extra runs would show
    three = _outputs(tmp_path / "c", fig)
    three[0].parent.mkdir()
    figure_job(fig, paths, {**sim, "seeds": 3}, res, three)
    assert three[0].read_bytes() != alone[0].read_bytes()
