"""Navigation-graph format: JSON, arrays, shortest paths, region_map.dat, validation."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from rliac.errors import DataError
from rliac.formats.graph import (
    MOVES,
    Learner,
    NavigationGraph,
    Region,
    check_frames,
    export_region_map,
    import_region_map,
    read_graph,
    write_graph,
)
from rliac.formats.regions import RegionTable


def _region(i, learner, nbs, times, stay=4.0, frames=("s_1", 0), corridor=False, xy=None):
    neighbours = dict.fromkeys(MOVES[:4])
    neighbours.update(nbs)
    tt = dict.fromkeys(MOVES)
    tt.update(times)
    tt["stay"] = stay
    return Region(
        id=i,
        learner=learner,
        corridor=corridor,
        centroid=xy,
        neighbours=neighbours,
        travel_time_s=tt,
        frames=frames,
    )


def square_graph() -> NavigationGraph:
    """0 -right- 1 -right- 2, 0 -down- 3 -right-> 2 (2 -down-> 3): two equal paths 0 -> 2."""
    regions = [
        _region(0, 0, {"right": 1, "down": 3}, {"right": 4, "down": 2}, xy=(0.0, 0.0)),
        _region(
            1, 0, {"left": 0, "right": 2}, {"left": 4, "right": 4}, xy=(1.0, 0.0), frames=("s_1", 1)
        ),
        _region(
            2,
            1,
            {"left": 1, "down": 3},
            {"left": 4, "down": 6},
            stay=3.0,
            xy=(2.0, 0.0),
            frames=("c_1", 0),
            corridor=True,
        ),
        _region(
            3,
            1,
            {"up": 0, "right": 2},
            {"up": 2, "right": 6},
            xy=(0.0, -0.5),
            frames=("c_1", 0),
            corridor=True,
        ),
    ]
    learners = [Learner(0, "room", False), Learner(1, "corridor", True)]
    return NavigationGraph(
        regions=regions,
        learners=learners,
        variant="short",
        speed_m_s=0.25,
        meta={"note": [1, 2]},
        learn_time_s=1.0,
    )


def test_json_round_trip(tmp_path):
    g = square_graph()
    p = tmp_path / "g.json"
    write_graph(p, g)
    back = read_graph(p)
    assert back == g
    obj = json.loads(p.read_text())
    assert obj["regions"][0]["neighbours"] == {"up": None, "down": 3, "left": None, "right": 1}
    assert obj["regions"][0]["frames"] == {"sequence": "s_1", "region": 0}
    assert obj["learners"][1] == {"id": 1, "name": "corridor", "corridor": True}
    assert obj["variant"] == "short" and obj["speed_m_s"] == 0.25


def test_arrays():
    g = square_graph()
    nb = g.neighbour_array()
    assert nb.shape == (4, 5) and nb.dtype.kind == "i"
    assert nb[0].tolist() == [0, 3, 0, 1, 0]  # up, left not allowed -> itself; stay itself
    tt = g.travel_time_array()
    assert tt[0].tolist() == [4.0, 2.0, 4.0, 4.0, 4.0]  # not allowed -> stay time
    assert tt[2].tolist() == [3.0, 6.0, 4.0, 3.0, 3.0]
    assert g.learner_array().tolist() == [0, 0, 1, 1]
    assert g.corridor_array().tolist() == [False, False, True, True]
    assert g.n_regions() == 4


def test_shortest_paths_known_distances_and_tie_break():
    dist, nxt = square_graph().shortest_paths()
    expected = np.array([[0, 4, 8, 2], [4, 0, 4, 6], [8, 4, 0, 6], [2, 6, 6, 0]], dtype=float)
    np.testing.assert_allclose(dist, expected)
    assert np.diag(nxt).tolist() == [0, 1, 2, 3]
    # 0 -> 2: via 1 (right) or via 3 (down) both take 8 s; "down" comes first in MOVES
    assert nxt[0, 2] == 3
    # 2 -> 0: via 1 (left) or 3 (down), 8 s each; "down" first
    assert nxt[2, 0] == 3
    assert nxt[1, 3] == 0 and nxt[3, 1] == 0 and nxt[3, 2] == 2 and nxt[1, 2] == 2
    # following next hops gives the distance
    for i in range(4):
        for j in range(4):
            k, t = i, 0.0
            while k != j:
                n = nxt[k, j]
                m = [d for d in MOVES[:4] if square_graph().regions[k].neighbours[d] == n][0]
                t += square_graph().regions[k].travel_time_s[m]
                k = n
            assert math.isclose(t, dist[i, j])


def test_shortest_paths_unreachable():
    g = square_graph()
    g.regions.append(_region(4, 1, {"up": 0}, {"up": 1}, corridor=True))  # one way 4 -> 0
    dist, nxt = g.shortest_paths()
    assert np.isinf(dist[0, 4]) and nxt[0, 4] == -1
    assert dist[4, 0] == 1 and nxt[4, 0] == 0


REGION_MAP = """\
# region=[up, down, left, right, stay],[timeup, timedown, ...],[modelidx]
#   0 --- 1
#         |
#         2 --- 3

0 = [0,0,0,1,0], [4,4,4,8,4], [0];
1 = [1,2,0,1,1], [4,16,8,4,4], [0];
  # an indented comment
2 = [1,2,2,3,1], [16,4,4,12.5,4], [1];
3 = [3, 3, 2, 3, 3],[4,4,12.5,4,4],[1];
"""


def test_import_region_map(tmp_path):
    p = tmp_path / "region_map.dat"
    p.write_text(REGION_MAP)
    g = import_region_map(p)
    assert g.n_regions() == 4
    r0 = g.regions[0]
    assert r0.neighbours == {"up": None, "down": None, "left": None, "right": 1}
    assert r0.travel_time_s == {"up": None, "down": None, "left": None, "right": 8.0, "stay": 4.0}
    assert g.regions[2].neighbours == {"up": 1, "down": None, "left": None, "right": 3}
    assert g.regions[3].travel_time_s["left"] == 12.5
    assert g.learner_array().tolist() == [0, 0, 1, 1]
    assert [lr.name for lr in g.learners] == ["learner0", "learner1"]
    assert all(r.centroid is None and r.frames is None and r.corridor is None for r in g.regions)
    # region 2's stay entry points to 1: kept as staying, and noted with its line
    assert g.neighbour_array()[2, 4] == 2
    assert any("line 9" in n and "region 2" in n for n in g.meta["import_notes"])


def test_region_map_round_trip(tmp_path):
    p = tmp_path / "a.dat"
    p.write_text(REGION_MAP)
    g = import_region_map(p)
    q = tmp_path / "b.dat"
    export_region_map(g, q)
    h = import_region_map(q)
    assert np.array_equal(g.neighbour_array(), h.neighbour_array())
    assert np.array_equal(g.travel_time_array(), h.travel_time_array())
    assert np.array_equal(g.learner_array(), h.learner_array())
    # and a JSON graph through region_map.dat
    s = square_graph()
    export_region_map(s, q)
    text = q.read_text()
    assert "0 = [0,3,0,1,0], [4,2,4,4,4], [0];" in text
    h = import_region_map(q)
    for a in ("neighbour_array", "travel_time_array", "learner_array"):
        assert np.array_equal(getattr(s, a)(), getattr(h, a)())
    assert [r.neighbours for r in h.regions] == [r.neighbours for r in s.regions]


@pytest.mark.parametrize(
    ("line", "match"),
    [
        ("2 = [1,2,2,3,2], [16,4,4,12.5,4], [1]", "expected"),  # no ';'
        ("2 = [1,2,2,2], [16,4,4,12.5,4], [1];", "5 value"),
        ("2 = [1,2,x,3,2], [16,4,4,12.5,4], [1];", "not a non-negative integer"),
        ("2 = [1,2,2,3,2], [16,4,4,abc,4], [1];", "not a number"),
        ("5 = [1,2,2,3,5], [16,4,4,12.5,4], [1];", "out of order"),
        ("2 = [1,9,2,3,2], [16,4,4,12.5,4], [1];", "out of range"),
    ],
)
def test_region_map_malformed_line_names_line_number(tmp_path, line, match):
    lines = REGION_MAP.splitlines()
    k = next(i for i, s in enumerate(lines) if s.startswith("2 ="))
    lines[k] = line
    p = tmp_path / "bad.dat"
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(DataError, match=match) as exc:
        import_region_map(p)
    assert f"{p}:{k + 1}:" in str(exc.value)


def test_region_map_disconnected_refused(tmp_path):
    p = tmp_path / "d.dat"
    p.write_text(
        "0 = [0,0,0,1,0], [4,4,4,8,4], [0];\n1 = [1,1,0,1,1], [4,4,8,4,4], [0];\n"
        "2 = [2,2,2,2,2], [4,4,4,4,4], [1];\n"
    )
    with pytest.raises(DataError, match=r"not connected: region 2") as exc:
        import_region_map(p)
    assert str(p) in str(exc.value)


def test_disconnected_graph_refused_naming_a_region():
    g = square_graph()
    g.regions.append(_region(4, 1, {}, {}, corridor=True))
    with pytest.raises(DataError, match="region 4 cannot be reached from region 0"):
        g.validate()
    g = square_graph()
    g.regions.append(_region(4, 1, {"up": 0}, {"up": 1}, corridor=True))  # reaches 0, never reached
    with pytest.raises(DataError, match="region 4 cannot be reached"):
        g.validate()
    g = square_graph()
    g.regions.append(_region(4, 1, {}, {}, corridor=True))
    g.regions[1].neighbours["down"] = 4  # 4 reached, but a dead end
    g.regions[1].travel_time_s["down"] = 3.0
    with pytest.raises(DataError, match="region 0 cannot be reached from region 4"):
        g.validate()


def test_validate_refuses_bad_moves():
    g = square_graph()
    g.validate()
    g.regions[0].neighbours["up"] = 7
    g.regions[0].travel_time_s["up"] = 3.0
    with pytest.raises(DataError, match=r"region 0: neighbours.up = 7 out of range"):
        g.validate()
    g = square_graph()
    g.regions[1].travel_time_s["right"] = None
    with pytest.raises(DataError, match="region 1: move right leads to region 2 but has no"):
        g.validate()
    g = square_graph()
    g.regions[3].travel_time_s["up"] = -1.0
    with pytest.raises(DataError, match=r"region 3: travel_time_s.up = -1.0"):
        g.validate()
    g = square_graph()
    g.regions[2].frames = None
    with pytest.raises(DataError, match="region 2: no frames"):
        g.validate()
    g.validate(require_frames=False)
    g = square_graph()
    g.regions[2].corridor = False
    with pytest.raises(DataError, match="region 2: corridor=False but its learner 1"):
        g.validate()


def test_read_graph_names_file_region_and_key(tmp_path):
    g = square_graph()
    p = tmp_path / "g.json"
    write_graph(p, g)
    obj = json.loads(p.read_text())
    obj["regions"][2]["travel_time_s"]["left"] = "fast"
    p.write_text(json.dumps(obj))
    with pytest.raises(DataError, match=r"g\.json: region 2: travel_time_s.left"):
        read_graph(p)
    obj["regions"][2]["travel_time_s"]["left"] = 4
    obj["regions"][1]["colour"] = "red"
    p.write_text(json.dumps(obj))
    with pytest.raises(DataError, match=r"region 1: unknown key\(s\) \['colour'\]"):
        read_graph(p)
    p.write_text("{not json")
    with pytest.raises(DataError, match="not JSON"):
        read_graph(p)
    with pytest.raises(DataError, match="not found"):
        read_graph(tmp_path / "missing.json")


def _table(seq, roles_by_region):
    rows, fr = [], 1
    for r, roles in enumerate(roles_by_region):
        for role in roles:
            rows.append((seq, fr, r, role))
            fr += 1
    frames = pd.DataFrame(rows, columns=["sequence", "frame", "region", "role"])
    n = len(roles_by_region)
    cen = pd.DataFrame(
        {
            "sequence": seq,
            "region": range(n),
            "x_m": 0.0,
            "y_m": 0.0,
            "theta_rad": 0.0,
            "frames": 0,
            "train_frames": 0,
            "eval_frames": 0,
        }
    )
    return RegionTable(frames=frames, centroids=cen)


def test_check_frames():
    g = square_graph()
    ok = {"s_1": _table("s_1", [["train", "eval"], ["train"]]), "c_1": _table("c_1", [["train"]])}
    check_frames(g, ok)
    bad = dict(ok, s_1=_table("s_1", [["train"], ["eval", "eval"]]))
    with pytest.raises(
        DataError,
        match="region 1 takes its frames from region 1 of s_1, which has no training frames",
    ):
        check_frames(g, bad)
    with pytest.raises(DataError, match="region 2 .* 'c_1', which has no region table"):
        check_frames(g, {"s_1": ok["s_1"]})


def _two_room_graph() -> NavigationGraph:
    """The square graph with two room learners (s_1, t_1) and the building layout saying
    which sequence each room's regions show."""
    g = square_graph()
    g.learners = [Learner(0, "s_1", False), Learner(1, "t_1", False), Learner(2, "corridor", True)]
    g.regions[1].learner, g.regions[1].frames = 1, ("t_1", 0)
    for r in g.regions[2:]:
        r.learner = 2
    g.meta = {
        "rooms": [{"learner": 0, "sequence": "s_1"}, {"learner": 1, "sequence": "t_1"}],
        "building": {"corridor": {"sequences": ["c_1"]}},
    }
    return g


TABLES = {
    "s_1": _table("s_1", [["train", "eval"], ["train"]]),
    "t_1": _table("t_1", [["train"]]),
    "c_1": _table("c_1", [["train"], ["train"]]),
}


@pytest.mark.parametrize(
    ("region", "learner", "frames", "words"),
    [
        (None, None, None, None),
        (
            1,
            0,
            ("t_1", 0),
            "region 1 belongs to learner 's_1' (sequence 's_1') but takes its "
            "frames from 't_1', the sequence of learner 't_1'",
        ),
        (
            0,
            None,
            ("c_1", 1),
            "room region 0 (learner 's_1') takes its frames from 'c_1', a corridor sequence",
        ),
        (
            3,
            None,
            ("s_1", 1),
            "corridor region 3 takes its frames from 's_1', the sequence of room learner 's_1'",
        ),
    ],
    ids=["consistent", "another room's learner", "room uses corridor frames", "corridor uses room"],
)
def test_frames_of_another_learners_sequence_are_warned(
    region, learner, frames, words, tmp_path, caplog
):
    g = _two_room_graph()
    if region is not None:
        if learner is not None:
            g.regions[region].learner = learner
        g.regions[region].frames = frames
    with caplog.at_level("WARNING", logger="rliac.formats.graph"):
        warnings = check_frames(g, TABLES)
    if words is None:
        assert warnings == [] and not caplog.records
        return
    assert len(warnings) == 1 and words in warnings[0]
    assert words in caplog.text
    caplog.clear()
    write_graph(tmp_path / "g.json", g)
    with caplog.at_level("WARNING", logger="rliac.formats.graph"):
        read_graph(tmp_path / "g.json")
    assert f"{tmp_path / 'g.json'}: {words}" in caplog.text
