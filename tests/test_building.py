"""The artificial building: navigation graphs from region tables, short and long corridor."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from rliac.building import build_graph, default_building, plot_graph
from rliac.errors import ConfigError, DataError
from rliac.formats.graph import DIRECTIONS, OPPOSITE, graph_to_dict, read_graph, write_graph
from rliac.formats.regions import RegionTable, read_regions, write_regions


def _table(seq, xy, *, per=8, eval_frames=3):
    """A region table with the given centroids and ``per`` frames per region."""
    rows, fr = [], 1
    for r in range(len(xy)):
        for j in range(per):
            rows.append((seq, fr, r, "eval" if j < eval_frames else "train"))
            fr += 1
    frames = pd.DataFrame(rows, columns=["sequence", "frame", "region", "role"])
    xy = np.asarray(xy, dtype=float)
    cen = pd.DataFrame(
        {
            "sequence": seq,
            "region": range(len(xy)),
            "x_m": xy[:, 0],
            "y_m": xy[:, 1],
            "theta_rad": 0.0,
            "frames": per,
            "train_frames": per - eval_frames,
            "eval_frames": eval_frames,
        }
    )
    return RegionTable(frames=frames, centroids=cen)


# centroids like the ci workflow's region tables (three regions along an arc per room)
CI = {
    "room1_1": [(0.0914, -0.2069), (0.3697, -0.6612), (0.7411, -1.0677)],
    "room2_1": [(-0.1014, -0.1644), (-0.3037, -0.5505), (-0.3971, -0.9439)],
    "room3_1": [(0.0654, -0.2031), (0.2489, -0.6859), (0.5558, -1.0930)],
    "background_1": [(0.1350, 0.0022), (0.4888, 0.0284)],
}


@pytest.fixture
def ci_tables(tmp_path):
    """The ci-like tables, written and read back through the region-table format."""
    out = {}
    for seq, xy in CI.items():
        f, c = tmp_path / f"{seq}_regions.tsv", tmp_path / f"{seq}_centroids.tsv"
        write_regions(f, c, _table(seq, xy))
        out[seq] = read_regions(f, c)
    return out


def _arc_table(seq, k, rng, radius=1.5):
    a = np.linspace(0, 1.5 * np.pi, k) + rng.uniform(-0.1, 0.1, k)
    return _table(seq, np.column_stack([radius * np.cos(a), radius * np.sin(a)]), per=12)


@pytest.fixture
def paper_tables():
    """Five rooms of 5-6 regions and two corridor sequences of 3 regions (paper, IV-A)."""
    rng = np.random.default_rng(0)
    out = {f"room{i}_1": _arc_table(f"room{i}_1", 5 + i % 2, rng) for i in range(1, 6)}
    for k in (1, 2):
        out[f"background_{k}"] = _table(f"background_{k}", [(0, 0), (1, 0), (2, 0.1)])
    return out


def _rooms(tables):
    return sorted(s for s in tables if s.startswith("room"))


def _corridors(tables):
    return sorted(s for s in tables if s.startswith("background"))


def _check(graph, n_rooms):
    graph.validate()
    dist, nxt = graph.shortest_paths()
    assert np.isfinite(dist).all() and (nxt >= 0).all()
    # one learner per room, in order, then one corridor learner shared by the corridor
    assert [lr.corridor for lr in graph.learners] == [False] * n_rooms + [True]
    la, cor = graph.learner_array(), graph.corridor_array()
    assert set(la[~cor]) == set(range(n_rooms)) and set(la[cor]) == {n_rooms}
    # symmetric moves
    for r in graph.regions:
        for d in DIRECTIONS:
            n = r.neighbours[d]
            if n is not None:
                assert graph.regions[n].neighbours[OPPOSITE[d]] == r.id, (r.id, d, n)
    # travel time = centroid distance / speed, rounded to 0.1 s
    speed = graph.speed_m_s
    for r in graph.regions:
        for d in DIRECTIONS:
            n = r.neighbours[d]
            if n is None:
                continue
            dist_m = np.hypot(*np.subtract(graph.regions[n].centroid, r.centroid))
            assert r.travel_time_s[d] == pytest.approx(max(0.1, round(dist_m / speed, 1)))
            assert abs(r.travel_time_s[d] - dist_m / speed) <= 0.05 + 1e-9 or dist_m < 0.0125
        assert r.travel_time_s["stay"] == pytest.approx(1.0 / speed)
    # every room has a door to the corridor
    for room in range(n_rooms):
        ids = [r.id for r in graph.regions if r.learner == room]
        assert any(
            cor[n] for i in ids for n in graph.regions[i].neighbours.values() if n is not None
        )


@pytest.mark.parametrize("variant", ["short", "long"])
def test_ci_building(ci_tables, variant, tmp_path):
    b = default_building(["room1_1", "room2_1", "room3_1"], ["background_1"])
    g = build_graph(ci_tables, b, variant)
    _check(g, 3)
    cor = g.corridor_array()
    assert g.variant == variant and g.learn_time_s == 1.0
    if variant == "short":
        assert cor.sum() == 2 and g.n_regions() == 11
    else:
        assert 0.4 <= cor.mean() <= 0.6
    # corridor nodes cycle through the corridor's regions
    frames = [g.regions[i].frames for i in np.flatnonzero(cor)]
    assert frames[:2] == [("background_1", 0), ("background_1", 1)]
    assert all(f == frames[k % 2] for k, f in enumerate(frames))
    # room nodes: each room's regions in order
    assert [r.frames for r in g.regions[:3]] == [("room1_1", k) for k in range(3)]
    # JSON round trip of a built graph
    write_graph(tmp_path / "g.json", g)
    assert read_graph(tmp_path / "g.json") == g
    # the figure
    written = plot_graph(g, tmp_path / f"graph_{variant}", f"ci building, {variant} corridor")
    assert [p.name for p in written] == [f"graph_{variant}.png", f"graph_{variant}.pdf"]
    assert all(p.stat().st_size > 1000 for p in written)


@pytest.mark.parametrize("variant", ["short", "long"])
def test_paper_building(paper_tables, variant):
    rooms = _rooms(paper_tables)
    g = build_graph(paper_tables, default_building(rooms, _corridors(paper_tables)), variant)
    _check(g, 5)
    cor = g.corridor_array()
    n_room_nodes = sum(len(paper_tables[s].centroids) for s in rooms)
    assert (~cor).sum() == n_room_nodes
    if variant == "short":
        assert cor.sum() == 2
        assert g.n_regions() == n_room_nodes + 2
    else:
        assert 0.4 <= cor.mean() <= 0.6
    assert g.meta["rooms_without_corridor_door"] == []
    # doors between side-by-side rooms of a row: room1-room2, room2-room3, room4-room5
    la = g.learner_array()
    pairs = {
        tuple(sorted((int(la[r.id]), int(la[n]))))
        for r in g.regions
        for n in r.neighbours.values()
        if n is not None and la[n] != la[r.id]
    }
    assert {(0, 1), (1, 2), (3, 4)} <= pairs
    assert not {(0, 3), (1, 4), (0, 4)} & pairs


def test_deterministic(paper_tables):
    b = default_building(_rooms(paper_tables), _corridors(paper_tables))
    for variant in ("short", "long"):
        a = build_graph(paper_tables, b, variant)
        c = build_graph(paper_tables, json.loads(json.dumps(b)), variant)
        assert a == c
        assert json.dumps(graph_to_dict(a)) == json.dumps(graph_to_dict(c))


def test_default_building_layout():
    b = default_building([f"r{i}_1" for i in range(5)], ["background_1"])
    assert [r["cell"] for r in b["rooms"]] == [[0, 0], [1, 0], [2, 0], [0, 1], [1, 1]]
    assert b["doors"] == [["r0_1", "r1_1"], ["r1_1", "r2_1"], ["r3_1", "r4_1"]]
    assert b["corridor"]["sequences"] == ["background_1"]
    assert b["speed_m_s"] == 0.25
    json.dumps(b)  # JSON-able


def test_speed_and_room_placement(ci_tables):
    b = default_building(["room1_1", "room2_1", "room3_1"], ["background_1"])
    g = build_graph(ci_tables, b, "short", speed_m_s=0.5)
    assert g.speed_m_s == 0.5 and g.regions[0].travel_time_s["stay"] == 2.0
    _check(g, 3)
    # regions keep their layout (relative to the room's mean) inside their room's cell
    for room in g.meta["rooms"]:
        x0, y0, x1, y1 = room["rect"]
        pts = np.array([r.centroid for r in g.regions if r.learner == room["learner"]])
        assert (pts[:, 0] > x0).all() and (pts[:, 0] < x1).all()
        assert (pts[:, 1] > y0).all() and (pts[:, 1] < y1).all()
    xy = np.array(CI["room1_1"])
    pts = np.array([r.centroid for r in g.regions[:3]])
    np.testing.assert_allclose(pts - pts.mean(0), xy - xy.mean(0), atol=1e-3)


def test_shrinks_large_rooms_into_their_cell():
    rng = np.random.default_rng(1)
    tables = {
        "big_1": _arc_table("big_1", 6, rng, radius=10.0),
        "small_1": _arc_table("small_1", 5, rng),
        "c_1": _table("c_1", [(0, 0)]),
    }
    b = default_building(["big_1", "small_1"], ["c_1"])
    g = build_graph(tables, b, "short")
    _check(g, 2)
    big = g.meta["rooms"][0]
    x0, y0, x1, y1 = big["rect"]
    pts = np.array([r.centroid for r in g.regions if r.learner == 0])
    assert big["scale"] < 1
    assert np.ptp(pts, axis=0).max() <= 0.8 * (x1 - x0) + 1e-6
    # one corridor region with frames, shared by both corridor nodes
    assert [r.frames for r in g.regions if r.corridor] == [("c_1", 0), ("c_1", 0)]


def test_more_rooms_than_the_short_corridor_can_take():
    rng = np.random.default_rng(2)
    rooms = [f"room{i}_1" for i in range(8)]
    tables = {s: _arc_table(s, 4, rng) for s in rooms}
    tables["c_1"] = _table("c_1", [(0, 0), (1, 0)])
    g = build_graph(tables, default_building(rooms, ["c_1"]), "short")
    g.validate()
    assert g.corridor_array().sum() == 2
    assert len(g.meta["rooms_without_corridor_door"]) == 2
    g = build_graph(tables, default_building(rooms, ["c_1"]), "long")
    _check(g, 8)


def test_single_region_rooms_and_custom_layout():
    tables = {
        "a_1": _table("a_1", [(0, 0)]),
        "b_1": _table("b_1", [(5, 5)]),
        "c_1": _table("c_1", [(0, 0), (1, 0), (2, 0)]),
    }
    b = {
        "rooms": [
            {"sequence": "a_1", "cell": [0, 1], "name": "A"},
            {"sequence": "b_1", "cell": [3, 0]},
        ],
        "corridor": {"sequences": ["c_1"], "short_nodes": 3},
    }
    g = build_graph(tables, b, "short")
    _check(g, 2)
    assert [lr.name for lr in g.learners] == ["A", "b_1", "corridor"]
    assert g.corridor_array().sum() == 3


def test_errors(ci_tables):
    b = default_building(["room1_1", "room2_1", "room3_1"], ["background_1"])
    with pytest.raises(ConfigError, match="variant"):
        build_graph(ci_tables, b, "medium")
    with pytest.raises(ConfigError, match=r"config: unknown key 'building.colour'"):
        build_graph(ci_tables, dict(b, colour="red"), "short")
    bad = json.loads(json.dumps(b))
    bad["rooms"][1]["cell"] = [0, 0]
    with pytest.raises(ConfigError, match=r"building.rooms\[1\].cell: \[0, 0\] already"):
        build_graph(ci_tables, bad, "short")
    bad = json.loads(json.dumps(b))
    bad["rooms"][0]["cell"] = [0, 2]
    with pytest.raises(ConfigError, match=r"building.rooms\[0\].cell"):
        build_graph(ci_tables, bad, "short")
    bad = json.loads(json.dumps(b))
    bad["doors"] = [["room1_1", "kitchen_1"]]
    with pytest.raises(ConfigError, match=r"building.doors\[0\]: 'kitchen_1'"):
        build_graph(ci_tables, bad, "short")
    with pytest.raises(ConfigError, match="building.speed_m_s"):
        build_graph(ci_tables, dict(b, speed_m_s=-1), "short")
    with pytest.raises(DataError, match="no region table for sequence 'room3_1'"):
        build_graph({k: v for k, v in ci_tables.items() if k != "room3_1"}, b, "short")
    empty = json.loads(json.dumps(b))
    empty["corridor"]["sequences"] = []
    with pytest.raises(DataError, match="corridor needs at least one region"):
        build_graph(ci_tables, empty, "short")


def test_room_region_without_training_frames_refused(ci_tables):
    t = ci_tables["room2_1"]
    f = t.frames.copy()
    f.loc[f.region == 1, "role"] = "eval"
    tables = dict(ci_tables, room2_1=RegionTable(frames=f, centroids=t.centroids))
    b = default_building(["room1_1", "room2_1", "room3_1"], ["background_1"])
    with pytest.raises(DataError, match="region 4 takes its frames from region 1 of room2_1"):
        build_graph(tables, b, "short")


def test_plot_with_thumbnails(paper_tables, tmp_path):
    g = build_graph(
        paper_tables, default_building(_rooms(paper_tables), _corridors(paper_tables)), "short"
    )
    rng = np.random.default_rng(0)
    thumbs = {r.id: rng.integers(0, 255, (48, 64, 3), dtype=np.uint8) for r in g.regions}
    (p,) = plot_graph(g, tmp_path / "fig.png", "thumbnails", thumbnails=thumbs)
    assert p.exists() and p.stat().st_size > 1000
    assert not (tmp_path / "fig.pdf").exists()


def test_the_defaults_are_the_schema_s():
    """Every key of a building description but the two the configuration does not set
    (doors, null there: the default layout's; corridor.sequences, the experiment's) is a
    schema key with the schema's default, both ways."""
    import rliac.config as rc
    from rliac.building import DEFAULTS

    props = rc.load_schema()["properties"]["building"]["properties"]
    corridor = props["corridor"]["properties"]
    assert set(DEFAULTS) == set(props) - {"rooms"}
    assert set(DEFAULTS["corridor"]) == set(corridor) | {"sequences"}
    for key, value in DEFAULTS.items():
        if key not in ("doors", "corridor"):
            assert value == props[key]["default"], key
    for key, value in DEFAULTS["corridor"].items():
        if key != "sequences":
            assert value == corridor[key]["default"], key
    assert (DEFAULTS["doors"], DEFAULTS["corridor"]["sequences"]) == ([], [])


def test_the_configuration_s_building_section_builds_the_same_graph(ci_tables):
    """The building section of a validated configuration (every default filled in from
    the schema) gives the graph of the default description."""
    import rliac.config as rc
    from rliac.formats.graph import graph_to_dict

    cfg = rc.validate_config({"experiment": "x"})["building"]
    spec = default_building(_rooms(ci_tables), _corridors(ci_tables))
    merged = dict(spec)
    for key, value in cfg.items():
        if value is not None and key != "corridor":
            merged[key] = value
    merged["corridor"] = {**spec["corridor"], **cfg["corridor"]}
    a = graph_to_dict(build_graph(ci_tables, spec, "long"))
    assert graph_to_dict(build_graph(ci_tables, merged, "long")) == a


def test_every_function_of_the_building_fits_on_a_screen():
    """The building package holds one idea per module and no function over 120 lines."""
    import ast
    from pathlib import Path

    import rliac.building

    root = Path(rliac.building.__file__).parent
    assert sorted(p.name for p in root.glob("*.py")) == [
        "__init__.py",
        "figure.py",
        "graph.py",
        "spec.py",
    ]
    long = []
    for path in root.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef) and node.end_lineno - node.lineno >= 120:
                long.append(f"{path.name}: {node.name}")
    assert long == []
