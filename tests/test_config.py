"""The configuration schema: defaults, refusals that name the key, derived values."""

from __future__ import annotations

import copy

import pytest
import yaml

import rliac.config as rc
from rliac.errors import ConfigError

from .conftest import REPO


def _load(name: str) -> dict:
    return rc.load_config(REPO / "config" / name)


@pytest.mark.parametrize("name", ["config.yaml", "ci.yaml", "rgbd-scenes.yaml"])
def test_shipped_configs_are_valid(name):
    cfg = _load(name)
    assert cfg["experiment"]
    assert cfg["dataset"]["source"] in ("synthetic", "rgbd-scenes")


def test_defaults_filled_from_schema():
    cfg = rc.validate_config({"experiment": "x"})
    assert cfg["seed"] == 0
    assert cfg["dataset"]["source"] == "synthetic"
    assert cfg["synthetic"]["rooms"] == 5
    assert cfg["synthetic"]["width"] == 640
    assert cfg["camera"] is None


def test_default_experiment_is_paper_scale():
    cfg = _load("config.yaml")
    assert cfg["synthetic"]["rooms"] >= 5
    assert cfg["synthetic"]["corridor_sequences"] >= 1


def test_odometry_threads_zero_means_every_core():
    # the odometry's own parameters take 0 (no limit); the schema must let it through
    from rliac.perception.odometry import OdometryParams

    cfg = rc.validate_config({"experiment": "x", "odometry": {"threads": 0}})
    assert cfg["odometry"]["threads"] == 0
    assert OdometryParams.from_config(cfg["odometry"]).threads == 0


def test_defaults_are_not_shared_between_configs():
    a = rc.validate_config({"experiment": "a"})
    a["synthetic"]["rooms"] = 2
    b = rc.validate_config({"experiment": "b"})
    assert b["synthetic"]["rooms"] == 5


@pytest.mark.parametrize(
    ("patch", "key", "words"),
    [
        ({"synthetic": {"romos": 3}}, "synthetic.romos", "unknown key"),
        ({"sed": 1}, "sed", "unknown key"),
        ({"synthetic": {"rooms": 0}}, "synthetic.rooms", "minimum"),
        ({"synthetic": {"width": "wide"}}, "synthetic.width", "not of type"),
        ({"dataset": {"source": "kinect"}}, "dataset.source", "is not one of"),
        ({"experiment": "a/b"}, "experiment", "does not match"),
        ({"camera": {"fx": 1, "fy": 1, "cx": 1}}, "camera", "required"),
        ({"dataset": {"archives": [{"url": "ftp://x"}]}}, "dataset.archives[0].url", "match"),
        (
            {"dataset": {"archives": [{"url": "http://x", "sha256": "abc"}]}},
            "dataset.archives[0].sha256",
            "match",
        ),
        ({"results": {"stand_in": {"rnd": 3}}}, "results.stand_in.rnd", "not of type"),
        ({"odometry": {"threads": -1}}, "odometry.threads", "minimum"),
    ],
)
def test_bad_values_name_the_key(patch, key, words):
    cfg = {"experiment": "x"}
    for k, v in patch.items():
        cfg[k] = copy.deepcopy(v)
    with pytest.raises(ConfigError) as err:
        rc.validate_config(cfg)
    msg = str(err.value)
    assert f"'{key}'" in msg
    assert words in msg


def test_rgbd_scenes_needs_sequences_and_a_source_of_data():
    with pytest.raises(ConfigError, match="room_sequences"):
        rc.validate_config({"experiment": "x", "dataset": {"source": "rgbd-scenes"}})
    with pytest.raises(ConfigError, match="dataset.root"):
        rc.validate_config(
            {"experiment": "x", "dataset": {"source": "rgbd-scenes", "room_sequences": ["desk_1"]}}
        )
    with pytest.raises(ConfigError, match="twice"):
        rc.validate_config(
            {
                "experiment": "x",
                "dataset": {
                    "source": "rgbd-scenes",
                    "root": "/data",
                    "room_sequences": ["desk_1", "desk_1"],
                },
            }
        )


def test_synthetic_refuses_real_dataset_keys():
    with pytest.raises(ConfigError, match="dataset.root"):
        rc.validate_config({"experiment": "x", "dataset": {"root": "/data"}})


def test_load_config_errors_name_the_file(tmp_path):
    with pytest.raises(ConfigError, match="not found"):
        rc.load_config(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("experiment: [unclosed\n")
    with pytest.raises(ConfigError, match="bad.yaml"):
        rc.load_config(bad)
    lst = tmp_path / "list.yaml"
    lst.write_text(yaml.safe_dump([1, 2]))
    with pytest.raises(ConfigError, match="mapping"):
        rc.load_config(lst)


def test_intrinsics_follow_the_synthetic_resolution():
    cfg = rc.validate_config({"experiment": "x", "synthetic": {"width": 320, "height": 240}})
    k = rc.intrinsics(cfg)
    assert (k.width, k.height) == (320, 240)
    assert k.fx == pytest.approx(570.3 / 2)
    assert k.cx == pytest.approx(159.5)
    cfg = rc.validate_config(
        {"experiment": "x", "camera": {"fx": 500.0, "fy": 501.0, "cx": 300.0, "cy": 200.0}}
    )
    k = rc.intrinsics(cfg)
    assert (k.fx, k.fy, k.cx, k.cy) == (500.0, 501.0, 300.0, 200.0)


def test_sequences_of_each_source():
    syn = rc.sequences(_load("ci.yaml"))
    assert syn[0] == ("room1", "room1_1", "room")
    assert [s for s in syn if s[2] == "corridor"] == [("background", "background_1", "corridor")]
    real = rc.sequences(_load("rgbd-scenes.yaml"))
    assert ("kitchen_small", "kitchen_small_1", "room") in real
    assert real[-1] == ("background", "background_1", "corridor")


def test_schema_file_in_package_is_the_workflow_schema():
    assert rc.schema_path().resolve() == (REPO / "workflow/schemas/config.schema.yaml").resolve()


def _documented_rows(text: str | None = None) -> dict[str, dict[str, str]]:
    """config/README.md's key tables (or ``text``'s): full dotted key -> {type, default}
    cells (a row of several keys, "`width`, `height`", is one entry per key, its cells
    split alike)."""
    import re

    if text is None:
        text = (REPO / "config" / "README.md").read_text()
    rows: dict[str, dict[str, str]] = {}
    prefix, header = None, None
    for line in text.splitlines():
        if line.startswith("## "):
            title = line[3:].strip()
            prefix = "" if title == "Top level" else title.strip("`") + "."
            header = None
            continue
        if not line.startswith("|") or prefix is None:
            header = None if not line.startswith("|") else header
            continue
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]
        if header is None:
            header = cells
            continue
        if set(cells[0]) <= set("-: ") or header[:2] != ["key", "type"]:
            continue
        names = [k.strip().strip("`") for k in cells[0].split(", ")]
        cell = dict(zip(header, cells, strict=True))
        for i, name in enumerate(names):
            entry = {}
            for col in ("type", "default"):
                if col in cell:
                    parts = cell[col].split(", ") if len(names) > 1 else [cell[col]]
                    entry[col] = parts[i] if len(parts) == len(names) else cell[col]
            key = prefix + name
            assert key not in rows, f"config/README.md documents {key} twice"
            rows[key] = entry
    return rows


def _schema_keys(props: dict, prefix: str = "") -> dict[str, dict]:
    """Every key a row must document: the leaves, and mappings that may be null."""
    out = {}
    for name, sub in props.items():
        types = sub.get("type")
        types = types if isinstance(types, list) else [types]
        if "properties" in sub and "null" not in types:
            out.update(_schema_keys(sub["properties"], prefix + name + "."))
        else:
            out[prefix + name] = sub
            if "properties" in sub:
                out.update(_schema_keys(sub["properties"], prefix + name + "."))
    return out


def _type_words(sub: dict) -> list[str]:
    """Words a type cell must hold for the schema entry ``sub``."""
    if "oneOf" in sub:
        return [w for alt in sub["oneOf"] for w in _type_words(alt)]
    types = sub.get("type")
    types = types if isinstance(types, list) else [types]
    words = [f"`{v}`" for v in sub.get("enum", [])]
    if not words:
        names = {"integer": "integer", "number": "number", "boolean": "boolean"}
        names |= {"array": "list", "object": "mapping"}
        words += [names[t] for t in types if t in names]
        if "string" in types:
            words.append(("string", "path", "name"))
    elif "null" in types:
        words.append("null")
    if "null" in types and "null" not in words:
        words.append("null")
    items = sub.get("items") or {}
    words += [f"`{v}`" for v in items.get("enum", [])]
    return words


def _range(sub: dict) -> tuple[float | None, float | None]:
    low = sub.get("minimum", sub.get("exclusiveMinimum"))
    return low, sub.get("maximum", sub.get("exclusiveMaximum"))


def test_every_schema_key_is_documented_cell_by_cell():
    """config/README.md has one row per schema key (full dotted key, both ways), whose
    default is the schema's, whose type names the schema's type (each allowed value of
    an enumeration), and whose range, where it states one, is the schema's."""
    import re

    rows = _documented_rows()
    keys = _schema_keys(rc.load_schema()["properties"])
    assert sorted(set(keys) - set(rows)) == [], "schema keys without a row in config/README.md"
    assert sorted(set(rows) - set(keys)) == [], "rows of config/README.md the schema lacks"
    wrong = []
    for key, sub in keys.items():
        row = rows[key]
        cell = row.get("type", "")
        for word in _type_words(sub):
            options = word if isinstance(word, tuple) else (word,)
            if not any(w in cell for w in options):
                wrong.append(f"{key}: type cell {cell!r} does not say {word!r}")
        bare = re.sub(r"`[^`]*`", "", cell)
        stated = re.search(r"(?<![\w.])(-?\d+(?:\.\d+)?)-(\d+(?:\.\d+)?)", bare)
        low, high = _range(sub)
        if stated and (float(stated[1]), float(stated[2])) != (low, high):
            wrong.append(f"{key}: range {stated[0]} in the table, {low}-{high} in the schema")
        bound = re.search(r">=? ?(-?\d+(?:\.\d+)?)", bare)
        if bound and float(bound[1]) != low:
            wrong.append(f"{key}: bound {bound[0]} in the table, {low} in the schema")
        if "default" not in row:
            assert "default" not in sub, key
            continue
        text = row["default"].strip()
        if text == "required":
            ok = "default" not in sub and key in rc.load_schema().get("required", [])
        else:
            ok = "default" in sub and yaml.safe_load(text.strip("`")) == sub["default"]
        if not ok:
            wrong.append(
                f"{key}: default {text!r} in the table, {sub.get('default')!r} in the schema"
            )
    assert wrong == [], "\n".join(wrong)


def test_the_documentation_check_sees_a_missing_row():
    """Without the row of regions.seed (a name documented in two other sections too)
    the rows lack exactly that key: the check compares full dotted keys."""
    text = (REPO / "config" / "README.md").read_text()
    lines = text.splitlines()
    at = next(
        i for i, line in enumerate(lines) if line.startswith("| `seed` | integer | `0` | k-means")
    )
    without = "\n".join(lines[:at] + lines[at + 1 :])
    assert set(_documented_rows(text)) - set(_documented_rows(without)) == {"regions.seed"}


def test_schema_defaults_equal_the_parameter_classes_defaults():
    """The schema (what the workflow uses) and each stage's parameter class (what the
    library and the `rliac` command use alone) give every key the same default."""
    import dataclasses
    import math

    from rliac.data.synthetic import SyntheticSpec
    from rliac.explore.planner import PlannerParams
    from rliac.explore.simulate import SimulationParams
    from rliac.perception.features import FeatureParams
    from rliac.perception.odometry import OdometryParams
    from rliac.perception.regions import RegionParams
    from rliac.perception.segmentation import SegmentationParams

    cfg = rc.validate_config({"experiment": "x"})
    classes = {
        "synthetic": SyntheticSpec,
        "regions": RegionParams,
        "odometry": OdometryParams,
        "features": FeatureParams,
        "segmentation": SegmentationParams,
        "simulation": SimulationParams,
        "planner": PlannerParams,
    }
    differ = []
    for section, cls in classes.items():
        obj = cls()
        shared = [f.name for f in dataclasses.fields(cls) if f.name in cfg[section]]
        assert shared, section
        for name in shared:
            a, b = cfg[section][name], getattr(obj, name)
            b = list(b) if isinstance(b, tuple) else b
            same = a == b or (
                isinstance(a, int | float) and isinstance(b, int | float) and math.isclose(a, b)
            )
            if not same:
                differ.append(f"{section}.{name}: schema {a!r}, {cls.__name__} {b!r}")
    assert differ == []


def _real(**dataset):
    return {
        "experiment": "x",
        "dataset": {
            "source": "rgbd-scenes",
            "root": "/data",
            "room_sequences": ["desk_1"],
            "corridor_sequences": ["background_1"],
            **dataset,
        },
    }


@pytest.mark.parametrize(
    ("cfg", "key", "words"),
    [
        (
            {"experiment": "x", "simulation": {"epsilon": float("nan")}},
            "simulation.epsilon",
            "not a finite number",
        ),
        (
            {"experiment": "x", "simulation": {"time_budget_s": float("inf")}},
            "simulation.time_budget_s",
            "not a finite number",
        ),
        (
            {"experiment": "x", "camera": {"fx": 1.0, "fy": float("nan"), "cx": 1, "cy": 1}},
            "camera.fy",
            "not a finite number",
        ),
        ({"experiment": "ci\n"}, "experiment", "control character"),
        (_real(room_sequences=["desk_1\n"]), "dataset.room_sequences[0]", "control character"),
        (_real(root="/data\t/x"), "dataset.root", "control character"),
        (
            {"experiment": "x", "simulation": {"strategies": ["rnd", "rndd"]}},
            "simulation.strategies[1]",
            "unknown strategy 'rndd'",
        ),
        (
            {"experiment": "x", "simulation": {"motivations": ["progress", "curiosity"]}},
            "simulation.motivations[1]",
            "unknown motivation 'curiosity'",
        ),
        (
            {"experiment": "x", "simulation": {"motivation_strategy": "../../x"}},
            "simulation.motivation_strategy",
            "not a valid strategy name",
        ),
        (
            {"experiment": "x", "simulation": {"motivation_strategy": "greedy"}},
            "simulation.motivation_strategy",
            "unknown strategy 'greedy'",
        ),
        (
            {"experiment": "x", "synthetic": {"corridor_sequences": 0}},
            "synthetic.corridor_sequences",
            "needs a corridor",
        ),
        (_real(corridor_sequences=None), "dataset.corridor_sequences", "corridor"),
        (_real(corridor_sequences=[]), "dataset.corridor_sequences", "corridor"),
        (
            {"experiment": "x", "building": {"rooms": [{"sequence": "room9_1", "cell": [0, 0]}]}},
            "building.rooms[0].sequence",
            "not a room sequence",
        ),
        (
            {"experiment": "x", "building": {"doors": [["room1_1", "desk_1"]]}},
            "building.doors[0]",
            "'desk_1' is not a room",
        ),
        (
            _real(root=None, archives=[{"url": "http://h/a.tar"}], download_dir="."),
            "dataset.download_dir",
            "must name a folder",
        ),
        (
            {"experiment": "x", "results": {"stand_in": {"nope": "rnd"}}},
            "results.stand_in.nope",
            "invalid key 'results.stand_in.nope': unknown strategy 'nope'",
        ),
        (
            {"experiment": "x", "results": {"stand_in": {"rnd": "nope"}}},
            "results.stand_in.rnd",
            "unknown strategy 'nope'",
        ),
        (
            {"experiment": "x", "results": {"stand_in": {"rnd": "rnd"}}},
            "results.stand_in.rnd",
            "a strategy cannot stand in for itself",
        ),
        (
            {
                "experiment": "x",
                "scenarios": {
                    "define": {"t": {"results": {"stand_in": {"rnd": "rnd"}}}},
                    "run": "all",
                },
            },
            "results.stand_in.rnd",
            "scenarios.define.t: invalid value for 'results.stand_in.rnd'",
        ),
    ],
)
def test_values_the_schema_lets_through_are_refused(cfg, key, words):
    with pytest.raises(ConfigError) as err:
        rc.validate_config(copy.deepcopy(cfg))
    msg = str(err.value)
    assert f"'{key}'" in msg
    assert words in msg


def test_a_stand_in_is_validated_and_empty_by_default():
    stand_in = {"rliac_backward": "rliac_time_aware"}
    cfg = rc.validate_config({"experiment": "x", "results": {"stand_in": stand_in}})
    assert cfg["results"]["stand_in"] == stand_in
    assert rc.validate_config({"experiment": "x"})["results"]["stand_in"] == {}


def test_the_real_building_is_accepted_with_a_corridor():
    cfg = rc.validate_config(_real())
    assert rc.sequences(cfg)[-1] == ("background", "background_1", "corridor")


def test_a_plugin_strategy_is_known_to_validation(tmp_path, monkeypatch):
    from rliac.explore.strategies import STRATEGIES

    (tmp_path / "rliac_test_plugin_ok.py").write_text(
        "from rliac.explore.strategies import STRATEGIES, register_strategy\n"
        "@register_strategy('nearest_first_test')\n"
        "class NearestFirst(STRATEGIES['rnd']):\n"
        "    pass\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    cfg = {"experiment": "x", "simulation": {"strategies": ["rnd_learn", "nearest_first_test"]}}
    with pytest.raises(ConfigError, match="unknown strategy 'nearest_first_test'"):
        rc.validate_config(copy.deepcopy(cfg))
    monkeypatch.setenv("RLIAC_PLUGINS", "rliac_test_plugin_ok")
    try:
        assert rc.validate_config(copy.deepcopy(cfg))["simulation"]["strategies"][1] == (
            "nearest_first_test"
        )
    finally:
        STRATEGIES.pop("nearest_first_test", None)


def test_a_plugin_that_does_not_import_is_named(tmp_path, monkeypatch):
    (tmp_path / "rliac_test_plugin_bad.py").write_text("raise RuntimeError('broken plugin')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("RLIAC_PLUGINS", "rliac_test_plugin_bad")
    with pytest.raises(ConfigError, match="RLIAC_PLUGINS.*broken plugin"):
        rc.validate_config({"experiment": "x"})
