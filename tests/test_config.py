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


def test_every_schema_key_is_documented():
    doc = (REPO / "config" / "README.md").read_text()
    schema = rc.load_schema()

    def keys(props, prefix=""):
        for name, sub in props.items():
            yield name
            if isinstance(sub, dict) and "properties" in sub:
                yield from keys(sub["properties"], prefix + name + ".")

    missing = [k for k in keys(schema["properties"]) if f"`{k}`" not in doc]
    assert not missing, f"keys missing from config/README.md: {missing}"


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
    ],
)
def test_values_the_schema_lets_through_are_refused(cfg, key, words):
    with pytest.raises(ConfigError) as err:
        rc.validate_config(copy.deepcopy(cfg))
    msg = str(err.value)
    assert f"'{key}'" in msg
    assert words in msg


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
