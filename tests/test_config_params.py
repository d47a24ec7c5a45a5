"""The parameter classes of the stages against their schema sections, both ways: every
field is a schema key and every schema key a field (but the keys listed as read
elsewhere), with the schema's default and type, so that renaming, adding or re-typing
a key in one place only fails here. And the one error format of
:func:`rliac.config.section_values`, which the classes of the later stages are built by."""

from __future__ import annotations

import collections.abc
import dataclasses
import inspect
import math
import types
import typing

import pytest

import rliac.config as rc
from rliac.errors import ConfigError

JSON_TYPES = {int: "integer", float: "number", str: "string", bool: "boolean"}


def _json_types(hint) -> set[str]:
    """The JSON-schema types a Python annotation allows (``int | None`` -> integer, null)."""
    if hint is type(None):
        return {"null"}
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        return set().union(*(_json_types(a) for a in typing.get_args(hint)))
    if origin in (tuple, list) or hint in (tuple, list):
        return {"array"}
    if origin in (dict, collections.abc.Mapping) or hint is dict:
        return {"object"}
    if hint in JSON_TYPES:
        return {JSON_TYPES[hint]}
    return {"other"}


def _schema_types(sub: dict) -> set[str]:
    t = sub["type"]
    return set(t) if isinstance(t, list) else {t}


def _classes():
    from rliac.data.synthetic import SyntheticSpec
    from rliac.explore.environment import SimulationParams
    from rliac.explore.planner import PlannerParams
    from rliac.perception.features import FeatureParams
    from rliac.perception.odometry import OdometryParams
    from rliac.perception.regions import RegionParams
    from rliac.perception.segmentation import SegmentationParams

    return {
        "synthetic": (SyntheticSpec, set()),
        "regions": (RegionParams, set()),
        "odometry": (OdometryParams, set()),
        "features": (FeatureParams, set()),
        "segmentation": (SegmentationParams, set()),  # its fixed fields: SEGMENTATION_FIXED
        # the sweep's keys (rliac.config.SWEEP_KEYS), read by the rules and
        # rliac.analysis.runs, not by one run (so not a run's parameters), and the grid
        # of the samples, which a run reads through its input files
        "simulation": (SimulationParams, {*rc.SWEEP_KEYS, "grid"}),
        "planner": (PlannerParams, set()),
    }


SEGMENTATION_FIXED = {
    "cluster_distance_pixels",
    "floor_min_distance_m",
    "horizontal_tolerance_deg",
    "jump_noise",
    "jump_slope",
    "max_below_fraction",
    "max_hole_fraction",
    "max_plane_attempts",
    "max_walls",
    "min_cluster_pixels",
    "min_plane_fraction",
    "min_support_area_m2",
    "min_wall_area_m2",
    "normal_span",
    "normal_window",
    "object_margin",
    "output_width",
    "parallel_tolerance_deg",
    "plane_distance_quadratic",
    "ransac_score_points",
    "support_adjacency",
    "support_gap_m",
}
"""Fields of SegmentationParams that are not configuration keys: the method's fixed
constants, and ``output_width`` (the features' width, set by the perception jobs). Listed
here so that a new field must be either a key of the schema or named here."""

PLANNER_FED = {"learn_time_s"}
"""Fields of PlannerParams that are not keys of the ``planner`` section but fed by the
simulation: the learn action's time, ``simulation.learn_time_s``, which the strategy
passes (one value for the world and the planner's episodes)."""

FIXED = {"segmentation": SEGMENTATION_FIXED, "planner": PLANNER_FED}


def _fields(cls, fixed: set[str] = frozenset()) -> dict[str, tuple[object, object]]:
    """name -> (default, annotation) of a dataclass, but the ``fixed`` fields."""
    hints = typing.get_type_hints(cls)
    out = {}
    names = {f.name for f in dataclasses.fields(cls)}
    assert fixed <= names, f"{cls.__name__} lacks {sorted(fixed - names)}"
    for f in dataclasses.fields(cls):
        if f.name in fixed:
            continue
        default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
        out[f.name] = (default, hints[f.name])
    return out


def _signature(func, skip: set[str]) -> dict[str, tuple[object, object]]:
    """name -> (default, annotation) of a constructor's keyword parameters."""
    hints = typing.get_type_hints(func)
    return {
        name: (p.default, hints[name])
        for name, p in inspect.signature(func).parameters.items()
        if name not in skip and name != "self"
    }


def _same(a, b) -> bool:
    b = list(b) if isinstance(b, tuple) else b
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, int | float) and isinstance(b, int | float):
        return math.isclose(a, b)
    return a == b


def _compare(section: str, found: dict, read_elsewhere: set[str], *, exact_types: bool):
    props = rc.load_schema()["properties"][section]["properties"]
    problems = []
    for key in sorted(set(props) - set(found) - read_elsewhere):
        problems.append(f"{section}.{key}: in the schema, not a parameter")
    for key in sorted(set(found) - set(props)):
        problems.append(f"{section}.{key}: a parameter, not in the schema")
    for key in sorted(set(found) & set(props)):
        default, hint = found[key]
        sub = props[key]
        if not _same(sub.get("default"), default):
            problems.append(f"{section}.{key}: default {sub.get('default')!r} vs {default!r}")
        schema_t, code_t = _schema_types(sub), _json_types(hint)
        if exact_types and schema_t != code_t or not schema_t <= code_t | {"other"}:
            problems.append(f"{section}.{key}: type {sorted(schema_t)} vs {hint}")
    return problems


@pytest.mark.parametrize("section", list(_classes()))
def test_every_field_of_a_parameter_class_is_its_schema_key(section):
    cls, read_elsewhere = _classes()[section]
    found = _fields(cls, FIXED.get(section, set()))
    assert _compare(section, found, read_elsewhere, exact_types=True) == []


def test_the_learner_and_the_tracker_take_the_schema_keys():
    """The forest's and the tracker's constructors (library classes: their types may be
    wider than the configuration's) have exactly the schema's keys and defaults."""
    from rliac.explore.learner import OnlineRandomForest
    from rliac.explore.progress import ProgressTracker

    forest = _signature(OnlineRandomForest.__init__, {"random_state"})
    # mode and measures are the run's (its strategy's and motivation's), not keys
    skip = {"region_learners", "mode", "measures", "random_state"}
    tracker = _signature(ProgressTracker.__init__, skip)
    assert _compare("learner", forest, set(), exact_types=False) == []
    assert _compare("progress", tracker, set(), exact_types=False) == []


def test_the_claims_take_the_results_defaults():
    """The claims' parameters (named after what they are, not after their keys) have the
    defaults of their ``results`` keys."""
    from rliac.analysis.claims import ClaimParams

    p = ClaimParams(horizon_s=1.0)
    res = rc.validate_config({"experiment": "x"})["results"]
    assert (p.alpha, p.margin, p.min_seeds, p.bootstrap) == (
        res["alpha"],
        res["equivalence_margin"],
        res["min_seeds"],
        res["bootstrap"],
    )
    fig6 = res["fig6"]
    assert p.fig6_combo == (fig6["graph"], fig6["strategy"], fig6["motivation"])
    assert p.fig6_frames == fig6["frames"]


def test_a_renamed_field_fails_the_comparison():
    """The comparison is not vacuous: a class whose field is renamed, or whose default
    or type differs, is reported both ways."""
    from rliac.explore.planner import PlannerParams

    fields = _fields(PlannerParams, PLANNER_FED)
    renamed = dict(fields)
    renamed["gama"] = renamed.pop("gamma")
    assert _compare("planner", renamed, set(), exact_types=True) == [
        "planner.gamma: in the schema, not a parameter",
        "planner.gama: a parameter, not in the schema",
    ]
    other = dict(fields, episodes=(999, int), horizon_s=(3600.0, int))
    assert _compare("planner", other, set(), exact_types=True) == [
        "planner.episodes: default 1000 vs 999",
        "planner.horizon_s: type ['number'] vs <class 'int'>",
    ]


def test_every_enumerated_value_is_accepted_by_its_class():
    """A value the schema allows is one the class takes (an enumeration renamed in the
    code, or in the schema, fails here)."""
    problems = []
    for section, (cls, _) in _classes().items():
        props = rc.load_schema()["properties"][section]["properties"]
        names = {f.name for f in dataclasses.fields(cls)}
        for key, sub in props.items():
            for value in sub.get("enum", []) if key in names else []:
                try:
                    cls.from_config({key: value}) if hasattr(cls, "from_config") else cls(
                        **{key: value}
                    )
                except (ConfigError, ValueError, TypeError) as exc:
                    problems.append(f"{section}.{key}={value!r}: {exc}")
    assert problems == []


# --- section_values: the one helper and its one error format ------------------------------


@pytest.mark.parametrize(
    ("section", "values", "message"),
    [
        ("planner", {"gama": 0.3}, "config: unknown key 'planner.gama' (allowed here: "),
        ("planner", {"gamma": "high"}, "config: invalid value for 'planner.gamma': 'high' is "),
        ("planner", {"gamma": 1.0}, "config: invalid value for 'planner.gamma': 1.0 is "),
        ("simulation", {"epsilon": float("nan")}, "'simulation.epsilon': nan is not a finite"),
        ("learner", {"n_estimators": 0}, "config: invalid value for 'learner.n_estimators': 0"),
        ("progress", {"variant": "x"}, "config: invalid value for 'progress.variant': 'x' is"),
        ("planner", {"mode": "time_aware"}, "'planner.mode': 'time_aware' is refused: the"),
        ("planner", [1], "config: invalid value for 'planner': expected a mapping"),
    ],
)
def test_section_values_refuses_with_one_format(section, values, message):
    with pytest.raises(ConfigError) as err:
        rc.section_values(section, values)
    assert message in str(err.value)


def test_section_values_fills_the_schema_defaults_and_takes_whole_floats():
    out = rc.section_values("planner", {"episodes": 200.0})
    assert out["episodes"] == 200 and isinstance(out["episodes"], int)
    assert (
        out["gamma"] == rc.load_schema()["properties"]["planner"]["properties"]["gamma"]["default"]
    )
    assert rc.section_values("planner", None) == rc.validate_config({"experiment": "x"})["planner"]


def test_the_classes_of_the_later_stages_refuse_in_that_format():
    from rliac.explore.environment import SimulationParams
    from rliac.explore.learner import OnlineRandomForest
    from rliac.explore.planner import PlannerParams
    from rliac.explore.progress import ProgressTracker

    for build, section in (
        (PlannerParams.from_config, "planner"),
        (SimulationParams.from_config, "simulation"),
        (OnlineRandomForest.from_config, "learner"),
        (lambda d: ProgressTracker.from_config(d, [0]), "progress"),
    ):
        with pytest.raises(ConfigError, match=rf"^config: unknown key '{section}\.typo'"):
            build({"typo": 1})


def test_the_time_aware_planner_is_only_the_strategy_s():
    """A configuration cannot make rliac_backward time-aware; the strategy
    rliac_time_aware still builds its time-aware planner from the same section."""
    import numpy as np

    from rliac.explore.strategies import STRATEGIES

    with pytest.raises(ConfigError, match="rliac_time_aware"):
        rc.validate_config({"experiment": "x", "planner": {"mode": "time_aware"}})
    nb = np.array([[1, 1, 0, 0, 0], [1, 1, 0, 0, 1]])
    tt = np.ones((2, 5))
    cfg = rc.validate_config({"experiment": "x", "planner": {"episodes": 5}})["planner"]
    assert STRATEGIES["rliac_time_aware"](nb, tt, planner=cfg).planner.params.mode == "time_aware"
    assert STRATEGIES["rliac_backward"](nb, tt, planner=cfg).planner.params.mode == "paper"
    # nor can a section given directly, outside a configuration
    with pytest.raises(ConfigError, match="'planner.mode': 'time_aware' is refused"):
        STRATEGIES["rliac_backward"](nb, tt, planner={"mode": "time_aware"})


def test_the_learn_time_is_one_value():
    """The learn time is one key, simulation.learn_time_s: the planner section has none
    (a configuration that sets one is told where it went), and the planner of every
    RL-IAC strategy, time-aware included, takes the world's."""
    import numpy as np

    from rliac.explore.environment import SimulationParams
    from rliac.explore.planner import time_aware_q
    from rliac.explore.strategies import STRATEGIES

    assert "learn_time_s" not in rc.load_schema()["properties"]["planner"]["properties"]
    with pytest.raises(ConfigError, match="'planner.learn_time_s' is no longer a key: the"):
        rc.validate_config({"experiment": "x", "planner": {"learn_time_s": 2.0}})
    cfg = rc.validate_config(
        {"experiment": "x", "simulation": {"learn_time_s": 2.5}, "planner": {"episodes": 5}}
    )
    params = SimulationParams.from_config(cfg["simulation"])
    assert params.learn_time_s == 2.5
    nb = np.array([[1, 1, 0, 0, 0], [1, 1, 0, 0, 1]])
    tt = np.ones((2, 5))
    for name in ("rliac_backward", "rliac_forward", "rliac_time_aware"):
        planner = STRATEGIES[name](nb, tt, params=params, planner=cfg["planner"]).planner
        assert planner.params.learn_time_s == 2.5, name
    # the time-aware planner's Q is that of a 2.5 s learn, not of the 1 s default
    reward = np.array([0.2, 0.5])
    g = cfg["planner"]["gamma_per_s"]
    q = planner.q_values(0, reward)
    np.testing.assert_allclose(q, time_aware_q(nb, tt, reward, g, 2.5), rtol=1e-9)
    assert not np.allclose(q, time_aware_q(nb, tt, reward, g, 1.0))
