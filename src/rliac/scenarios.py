"""Scenarios: named sets of configuration overrides, run beside the base experiment.

A *scenario* (in the manner of PyPSA-Eur's) is a name and a set of overrides of the
configuration's later stages, written under ``scenarios.define`` (config/README.md)::

    scenarios:
      define:
        gamma_03:
          description: the authors' discount
          planner: {gamma: 0.3}
      run: [gamma_03]            # or: all; default []: no scenario runs

Its *merged configuration* is the experiment's with the overrides merged in (mappings
key by key, anything else replaced), validated against the schema before any job
(:func:`load_scenarios`): an error names the key as written, e.g.
``scenarios.define.gamma_03.planner.gama``. Overrides may touch only the stages after
perception: the run-level keys of ``simulation`` (not the sweep's own ``graphs``,
``strategies``, ``motivations``, ``motivation_strategy``; ``seeds`` and ``first_seed``
may be overridden: a scenario that changes only ``first_seed`` grades the same
configuration on other runs of the base sweep, a control of how much a verdict moves
with the seeds alone, ``config/ablation.yaml``'s ``other_seeds``), ``learner``,
``progress``, ``planner`` and ``results``, and the top-level ``simulation_seed`` (the
seeds of the runs: a scenario that changes only it repeats the experiment with other
runs, which says whether a verdict depends on the seeds, ``config/stability.yaml``).
The data and the perception are the base experiment's; so are the learning samples,
unless the scenario sets another ``simulation.grid``: it then samples the base
experiment's caches on its own grid, under its own folder
(:meth:`Scenario.own_samples`), and reruns every run.

Only what differs is rerun. :data:`AFFECTS` says which runs each configuration key can
change; a scenario reruns, under its own folder, the runs that one of its overridden
keys affects (all of them with ``reruns: all``) and takes every other run from the
base sweep (the same seed gives the same run). A key of :data:`CONDITIONAL` is read by a
run only under a condition that every run checks, whatever the key's value, and records
in its log; a scenario run whose only overrides are such keys copies the base run of the
same seed when the base run's log says none of them decided anything (the rerun would be
that run, byte for byte; :func:`reuse_base_run`), and is simulated otherwise. Its
outputs::

    results/<experiment>/scenarios/<name>/runs/<graph>/<strategy>/<motivation>/seed<k>.tsv
    results/<experiment>/scenarios/<name>/tables/claims.tsv
    results/<experiment>/scenarios/<name>/samples/<sequence>.npz   (its own grid only)

and, over the base experiment (``default``) and every scenario that runs, the
ablation (:mod:`rliac.analysis.ablation`): ``results/<experiment>/tables/ablation.tsv``
and ``figures/ablation.png``.
"""

from __future__ import annotations

import copy
import fnmatch
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from rliac.errors import ConfigError

NAME_PATTERN = re.compile(r"[a-z][a-z0-9_]*")
"""A scenario's name, matched in full (it is a folder name and a column label)."""

BASE = "default"
"""The name the base experiment goes by in the ablation table; no scenario may take it."""

SECTIONS = ("simulation", "learner", "progress", "planner", "results")
"""The configuration sections a scenario may override."""

TOP_KEYS = ("simulation_seed",)
"""The top-level (scalar) configuration keys a scenario may override."""

OVERRIDABLE = SECTIONS + TOP_KEYS

KEPT_KEYS = ("graphs", "strategies", "motivations", "motivation_strategy")
"""Keys of ``simulation`` a scenario may not override: the sweep stays the base one."""

RERUNS = ("auto", "all")
"""Values of a scenario's ``reruns``: the runs its keys affect (:data:`AFFECTS`), or all."""


# --- which configuration keys affect which runs -----------------------------------------


@dataclass(frozen=True)
class Runs:
    """A set of runs of the sweep, described in words and decided per run by
    ``select(strategy_class, motivation)``."""

    description: str
    select: Callable[[type, str], bool] = field(repr=False, compare=False)

    def __call__(self, strategy_class: type, motivation: str) -> bool:
        return bool(self.select(strategy_class, motivation))


def _rliac_class() -> type:
    from rliac.explore.strategies import RLIAC

    return RLIAC


def _iac_class() -> type:
    from rliac.explore.strategies import IAC

    return IAC


EVERY_RUN = Runs("every run", lambda cls, m: True)
NO_RUN = Runs("no run (the analysis only, or which runs rather than how)", lambda cls, m: False)
RLIAC_RUNS = Runs(
    "the RL-IAC strategies (subclasses of rliac.explore.strategies.RLIAC)",
    lambda cls, m: issubclass(cls, _rliac_class()),
)
IAC_RUNS = Runs(
    "IAC (rliac.explore.strategies.IAC and its subclasses)",
    lambda cls, m: issubclass(cls, _iac_class()),
)
UNCERTAINTY_RUNS = Runs(
    "the runs driven by the motivation uncertainty", lambda cls, m: m == "uncertainty"
)
PROGRESS_RUNS = Runs(
    "the runs whose strategy reads the learning progress: through the motivation "
    "progress, or directly (Strategy.reads)",
    lambda cls, m: ("motivation" in cls.reads and m == "progress") or "progress" in cls.reads,
)

AFFECTS: tuple[tuple[str, Runs], ...] = (
    ("simulation_seed", EVERY_RUN),
    ("simulation.seeds", NO_RUN),
    ("simulation.first_seed", NO_RUN),
    ("simulation.grid", EVERY_RUN),
    ("simulation.epsilon", RLIAC_RUNS),
    ("simulation.epsilon_move", RLIAC_RUNS),
    ("simulation.iac_epsilon", IAC_RUNS),
    ("progress.uncertainty", UNCERTAINTY_RUNS),
    ("progress.sign", PROGRESS_RUNS),
    ("progress.rmax_samples", PROGRESS_RUNS),
    ("planner.*", RLIAC_RUNS),
    ("results.*", NO_RUN),
)
"""Which runs a configuration key can change: ``(pattern, runs)``, the first pattern
(:mod:`fnmatch`, on the dotted key) that matches decides; a key no pattern matches
changes every run (conservative). Each entry is what the code reads: only RL-IAC's
``plan`` reads ``epsilon`` and ``epsilon_move``, only IAC's ``iac_epsilon``, only RL-IAC
builds a planner, only the uncertainty motivation reads the uncertainty's form, only
the progress (the motivation, or a strategy reading it) reads its sign and its R-MAX
length, the
results stage reads ``results`` after the runs, ``seeds`` and ``first_seed`` say which
runs there are, not what one run does, ``grid`` makes the samples every run learns and is
evaluated on, and ``simulation_seed`` gives every run another seed.
``tests/test_scenarios.py`` checks each entry on a small world: a run that a key does
not affect is byte-identical with and without it.

A strategy or motivation that is not one of rliac's own (a plugin) is conservatively
taken to be affected by every key whose runs are not :data:`NO_RUN`."""


CONDITIONAL: tuple[str, ...] = ("learner.one_class_start", "progress.undefined_f1")
"""Keys that a run of rliac's own strategies and motivations reads only under a
condition: ``learner.one_class_start`` when a learner's first salient sample comes after
its first update or in a first update without class 0 (until then both values predict 0
everywhere), ``progress.undefined_f1`` when an F1 is undefined where the region's
previous error is not 1 (the one case in which its values differ). Every run checks both
conditions whatever the values and writes whether each was met to its log
(:meth:`rliac.explore.environment.ExplorationEnv.decided_choices`, the run log's
``rliac.decided`` record): a key that never decided anything in a run would have left
that run exactly as it is with any other value. ``tests/test_conditional_choices.py`` reruns such
runs with the other values and compares the bytes."""


def runs_affected_by(key: str) -> Runs:
    """The runs the dotted configuration key ``key`` can change (:data:`AFFECTS`)."""
    for pattern, runs in AFFECTS:
        if fnmatch.fnmatchcase(key, pattern):
            return runs
    return EVERY_RUN


OWN_MODULES = (
    "rliac.explore.strategies",
    "rliac.explore.motivations",
    "rliac.explore.progress",
)
"""The modules of rliac's own strategies and motivations, which :data:`AFFECTS` describes
(plugins are ``strategy_<name>`` / ``motivation_<name>`` modules, or named in
``RLIAC_PLUGINS``)."""


def _own(cls: type) -> bool:
    return cls.__module__ in OWN_MODULES


def _classes(strategy: str, motivation: str) -> tuple[type, Any]:
    from rliac.explore.plugins import load_plugins
    from rliac.explore.progress import MOTIVATIONS
    from rliac.explore.strategies import STRATEGIES

    load_plugins()
    try:
        return STRATEGIES[strategy], MOTIVATIONS[motivation]
    except KeyError as exc:
        raise ConfigError(f"scenarios: unknown strategy or motivation {exc.args[0]!r}") from None


def affects(key: str, strategy: str, motivation: str) -> bool:
    """Whether the configuration key ``key`` can change a run of ``strategy`` driven by
    ``motivation`` (both registered names)."""
    runs = runs_affected_by(key)
    if runs is NO_RUN:
        return False
    cls, mot = _classes(strategy, motivation)
    if not (_own(cls) and _own(mot)):
        return True  # a plugin: it may read any key
    return runs(cls, motivation)


# --- merging and validation -------------------------------------------------------------


def merge(base: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """A deep copy of ``base`` with ``overrides`` merged in: mappings key by key,
    anything else (numbers, strings, lists, null) replaced."""
    out = copy.deepcopy(dict(base))
    for key, value in overrides.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def leaf_keys(overrides: Mapping[str, Any], prefix: str = "") -> list[str]:
    """The dotted keys of the values ``overrides`` sets (``planner.gamma``), sorted (an
    empty mapping sets nothing: merged, it changes nothing)."""
    out = []
    for key, value in overrides.items():
        dotted = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, Mapping):
            out += leaf_keys(value, dotted)
        else:
            out.append(dotted)
    return sorted(out)


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def _text(value: Any) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if value is None:
        return "null"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_text(v) for v in value) + "]"
    return str(value)


@dataclass(frozen=True)
class Scenario:
    """One scenario: its ``name``, its ``overrides`` (section -> keys, as written), the
    ``config`` it runs with (the experiment's, the overrides merged in, validated, every
    default filled in; its own ``scenarios`` section is empty), ``reruns`` (:data:`RERUNS`) and
    a one-line ``description`` (may be empty)."""

    name: str
    overrides: Mapping[str, Any]
    config: Mapping[str, Any]
    reruns: str = "auto"
    description: str = ""
    _decided: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    @property
    def keys(self) -> list[str]:
        """The dotted keys the scenario overrides, sorted."""
        return leaf_keys(self.overrides)

    def changes(self) -> str:
        """The overrides in one line: ``planner.gamma=0.3, planner.mode=exact``."""

        def value(key: str) -> Any:
            v: Any = self.overrides
            for part in key.split("."):
                v = v[part]
            return v

        return ", ".join(f"{k}={_text(value(k))}" for k in self.keys)

    def own_samples(self, base: Mapping[str, Any]) -> bool:
        """Whether the scenario learns on samples of its own: its ``simulation.grid``
        differs from that of the experiment ``base`` (whose caches it samples anew)."""
        return int(self.config["simulation"]["grid"]) != int(base["simulation"]["grid"])

    def reruns_run(self, strategy: str, motivation: str) -> bool:
        """Whether the scenario reruns the runs of ``strategy`` with ``motivation``
        (else it takes them from the base sweep)."""
        if self.reruns == "all":
            return True
        pair = (strategy, motivation)
        if pair not in self._decided:
            self._decided[pair] = any(affects(k, strategy, motivation) for k in self.keys)
        return self._decided[pair]

    def conditional_keys(self, strategy: str, motivation: str) -> list[str]:
        """The keys whose record in the base run's log decides whether the scenario's
        run of ``strategy`` with ``motivation`` is the base run (:data:`CONDITIONAL`):
        the scenario's keys that affect the run, when the scenario reruns it, its
        ``reruns`` is ``auto``, every such key is conditional and both the strategy and
        the motivation are rliac's own; else ``[]`` (the run is simulated)."""
        if self.reruns != "auto" or not self.reruns_run(strategy, motivation):
            return []
        keys = [k for k in self.keys if affects(k, strategy, motivation)]
        if not all(k in CONDITIONAL for k in keys):
            return []
        cls, mot = _classes(strategy, motivation)
        return keys if _own(cls) and _own(mot) else []


def defined(config: Mapping[str, Any]) -> dict[str, Any]:
    """``scenarios.define`` of a configuration ({} if there is none)."""
    section = config.get("scenarios") or {}
    return dict(section.get("define") or {})


def selected(config: Mapping[str, Any]) -> list[str]:
    """The names of the scenarios that run (``scenarios.run``; ``all``: every defined
    one, in the order of ``define``), checked to be defined."""
    section = config.get("scenarios") or {}
    run = section.get("run", [])
    names = defined(config)
    if run == "all":
        return list(names)
    if isinstance(run, str) or not isinstance(run, Sequence):
        raise ConfigError(
            f"config: invalid value for 'scenarios.run': {run!r} (a list of scenario names, or all)"
        )
    for i, name in enumerate(run):
        if name not in names:
            raise ConfigError(
                f"config: invalid value for 'scenarios.run[{i}]': {name!r} is not defined in "
                f"scenarios.define (defined: {', '.join(names) or 'none'})"
            )
    if len(set(run)) != len(run):
        raise ConfigError("config: invalid value for 'scenarios.run': a scenario is listed twice")
    return list(run)


def _check_overrides(name: str, spec: Mapping[str, Any], source: str) -> None:
    where = f"scenarios.define.{name}"
    if not isinstance(name, str) or not NAME_PATTERN.fullmatch(name):
        raise ConfigError(
            f"{source}: invalid scenario name {name!r} in 'scenarios.define' (it must match "
            f"{NAME_PATTERN.pattern} in full: lower-case letters, digits and _)"
        )
    if name == BASE:
        raise ConfigError(
            f"{source}: invalid scenario name '{BASE}' in 'scenarios.define': it names the base "
            "experiment in the ablation table"
        )
    if not isinstance(spec, Mapping):
        raise ConfigError(f"{source}: invalid value for '{where}': expected a mapping of overrides")
    allowed = set(OVERRIDABLE) | {"reruns", "description"}
    for key, value in spec.items():
        if key not in allowed:
            raise ConfigError(
                f"{source}: unknown key '{where}.{key}' (allowed here: "
                f"{', '.join(sorted(allowed))}; a scenario overrides only the stages after "
                "perception)"
            )
        if key in SECTIONS and not isinstance(value, Mapping):
            raise ConfigError(
                f"{source}: invalid value for '{where}.{key}': expected a mapping of keys"
            )
        if key in TOP_KEYS and isinstance(value, Mapping | list):
            raise ConfigError(f"{source}: invalid value for '{where}.{key}': expected a number")
    reruns = spec.get("reruns", "auto")
    if reruns not in RERUNS:
        raise ConfigError(
            f"{source}: invalid value for '{where}.reruns': {reruns!r} (one of {', '.join(RERUNS)})"
        )
    for key in KEPT_KEYS:
        if key in (spec.get("simulation") or {}):
            raise ConfigError(
                f"{source}: invalid key '{where}.simulation.{key}': a scenario keeps the base "
                f"sweep ({', '.join(KEPT_KEYS)}: the graphs, strategies and motivations of "
                "the runs); seeds may be overridden"
            )
    overrides = {k: spec[k] for k in OVERRIDABLE if k in spec}
    if not leaf_keys(overrides):
        raise ConfigError(f"{source}: '{where}' overrides nothing")


def build_scenario(
    config: Mapping[str, Any], name: str, spec: Mapping[str, Any], source: str = "config"
) -> Scenario:
    """The scenario ``name`` of ``spec`` (its entry in ``scenarios.define``) over the
    validated ``config``: checked, merged and validated; :class:`ConfigError` naming
    ``scenarios.define.<name>.<section>.<key>``."""
    from rliac.config import check_consistency, validate_config

    _check_overrides(name, spec, source)
    overrides = _plain({k: spec[k] for k in OVERRIDABLE if k in spec})
    merged = merge(_base_config(config, scenario_seeds(config)), overrides)
    own = "claim_seeds" in (overrides.get("results") or {})
    if _seeds(merged) != _seeds(config) and not own:
        merged["results"] = dict(merged["results"], claim_seeds={})
    prefix = f"scenarios.define.{name}"
    validate_config(merged, source=source, key_prefix=prefix, consistency=False)
    check_consistency(merged, f"{source}, {prefix}")
    return Scenario(
        name=name,
        overrides=overrides,
        config=merged,
        reruns=str(spec.get("reruns", "auto")),
        description=str(spec.get("description", "") or ""),
    )


def _seeds(config: Mapping[str, Any]) -> range:
    """The seed numbers of the sweep of ``config`` (:func:`rliac.analysis.runs.sweep_seeds`)."""
    from rliac.analysis.runs import sweep_seeds

    return sweep_seeds(config["simulation"])


def _base_config(config: Mapping[str, Any], seeds: int) -> dict[str, Any]:
    """A plain copy of ``config`` without its ``scenarios`` section, with ``seeds``
    seeds per group: what a scenario's overrides are merged into. On other seeds than
    the experiment's, every claim row is graded on those (no ``results.claim_seeds``:
    the rows with seeds of their own have them only in the experiment itself)."""
    base = {k: v for k, v in _plain(config).items() if k != "scenarios"}
    base["simulation"] = dict(base["simulation"], seeds=seeds)
    if seeds != int(config["simulation"]["seeds"]):
        base["results"] = dict(base.get("results") or {}, claim_seeds={})
    return base


def scenario_seeds(config: Mapping[str, Any]) -> int:
    """The number of seeds of a scenario that does not set ``simulation.seeds`` itself:
    ``scenarios.seeds``, at most the experiment's ``simulation.seeds`` (the
    experiment's when null or missing)."""
    seeds = int(config["simulation"]["seeds"])
    cap = (config.get("scenarios") or {}).get("seeds")
    return seeds if cap is None else min(int(cap), seeds)


def base_at_seeds(config: Mapping[str, Any]) -> Scenario | None:
    """The base experiment graded on the scenarios' seeds, when they are fewer than its
    own (:func:`scenario_seeds`): a scenario named :data:`BASE` without overrides, so
    it reruns nothing and reads the first seeds of the base sweep. The ablation compares
    the scenarios with it rather than with the experiment's own claims table, so that a
    verdict never differs by the number of seeds alone. None when the seeds are the
    same."""
    n = scenario_seeds(config)
    if n == int(config["simulation"]["seeds"]):
        return None
    return Scenario(
        name=BASE,
        overrides={},
        config=_base_config(config, n),
        description=f"the base experiment graded on its first {n} seeds (scenarios.seeds)",
    )


def ablation_base_table(config: Mapping[str, Any], experiment_dir: str) -> str:
    """The claims table the ablation compares the scenarios with: the experiment's, or
    that of :func:`base_at_seeds` under ``<experiment_dir>/scenarios/default``."""
    if base_at_seeds(config) is None:
        return claims_table(experiment_dir, BASE)
    return f"{scenario_dir(experiment_dir, BASE)}/tables/claims.tsv"


def load_scenarios(config: Mapping[str, Any], source: str = "config") -> dict[str, Scenario]:
    """Every scenario of ``scenarios.define``, checked, merged into the validated
    ``config`` and validated, in the order of ``define`` (``scenarios.run`` checked too).
    :class:`ConfigError` naming the key of the first problem."""
    out = {
        name: build_scenario(config, name, spec, source) for name, spec in defined(config).items()
    }
    selected(config)
    return out


def scenarios_to_run(config: Mapping[str, Any], source: str = "config") -> list[Scenario]:
    """The scenarios of ``scenarios.run``, in its order (:func:`load_scenarios`)."""
    every = load_scenarios(config, source)
    return [every[name] for name in selected(config)]


# --- paths ------------------------------------------------------------------------------


def run_table(root: str, graph: str, strategy: str, motivation: str, seed: int) -> str:
    """``<root>/runs/<graph>/<strategy>/<motivation>/seed<k>.tsv``."""
    return f"{root}/runs/{graph}/{strategy}/{motivation}/seed{seed}.tsv"


def scenario_dir(experiment_dir: str, name: str) -> str:
    """``<experiment_dir>/scenarios/<name>``: everything the scenario makes."""
    return f"{experiment_dir}/scenarios/{name}"


def claims_table(experiment_dir: str, name: str) -> str:
    """The claims table of the base experiment (``name`` :data:`BASE`) or of a scenario."""
    root = experiment_dir if name == BASE else scenario_dir(experiment_dir, name)
    return f"{root}/tables/claims.tsv"


def _sweep(config: Mapping[str, Any]) -> Iterable[tuple[str, str, str, int]]:
    """The runs of the sweep, then the further seeds of the claim rows graded on seeds
    of their own (``results.claim_seeds``)."""
    from rliac.analysis.runs import claim_runs, sweep_seeds
    from rliac.config import sweep_combos

    sim = config["simulation"]
    for graph in sim["graphs"]:
        for strategy, motivation in sweep_combos(config):
            for k in sweep_seeds(sim):
                yield graph, strategy, motivation, k
    for key in claim_runs(config):
        yield key.graph, key.strategy, key.motivation, key.seed


def base_runs(config: Mapping[str, Any], experiment_dir: str) -> list[str]:
    """Every run table of the base sweep."""
    return [run_table(experiment_dir, *run) for run in _sweep(config)]


def claims_read(config: Mapping[str, Any]) -> set[tuple[str, str, str]]:
    """The (graph, strategy, motivation) runs that the claims read from the sweep of the
    (merged) configuration ``config``: those of
    :func:`rliac.analysis.claims.combos_read`, with the configuration's stand-ins."""
    from rliac.analysis.claims import ClaimParams, combos_read

    params = ClaimParams.from_config(config["simulation"], config["results"], config["seed"])
    return set(combos_read(config["simulation"]["graphs"], params))


def scenario_runs(
    scenario: Scenario, experiment_dir: str, scenarios_dir: str | None = None
) -> list[tuple[str, bool]]:
    """Every run table the scenario's claims read, in sweep order, as ``(path, rerun)``:
    under the scenario's folder (``rerun`` True) the runs its overrides affect, the
    others the base sweep's (with its seeds, when ``simulation.seeds`` is overridden:
    a base run of seed ``k`` is the same file whatever the number of seeds).
    ``scenarios_dir``: where the scenarios' folders are (default
    ``<experiment_dir>/scenarios``).

    Runs of the sweep that no claim reads (:func:`claims_read`, e.g. the time-aware
    planner's unless it stands in for another strategy) are not listed: a scenario does
    not make them, and its claims table is the same without them. Any of them can still
    be made by its path."""
    if scenarios_dir is None:
        own = scenario_dir(experiment_dir, scenario.name)
    else:
        own = f"{scenarios_dir}/{scenario.name}"
    read = claims_read(scenario.config)
    out = []
    for graph, strategy, motivation, k in _sweep(scenario.config):
        if (graph, strategy, motivation) not in read:
            continue
        rerun = scenario.reruns_run(strategy, motivation)
        root = own if rerun else experiment_dir
        out.append((run_table(root, graph, strategy, motivation, k), rerun))
    return out


def reuse_base_run(
    keys: Sequence[str],
    base_table: str,
    base_log: str,
    out_table: str,
    out_log: str,
) -> tuple[bool, str]:
    """Copy the base run to a scenario's run if none of ``keys`` (:data:`CONDITIONAL`)
    decided anything in it, by the base run log's ``rliac.decided`` record.

    Returns ``(copied, reason)``: whether the table and the log were copied (each
    atomically) and a sentence for the job's log. Nothing is written when a key decided
    something or the base log does not record it (a log of older code): the run is
    then to be simulated.
    """
    import shutil

    from rliac.atomic import atomic_path
    from rliac.formats.runlog import read_run_decided

    decided = read_run_decided(base_log)
    unknown = [k for k in keys if k not in decided]
    if unknown:
        return False, f"{base_log} does not record whether {', '.join(unknown)} decided anything"
    used = [k for k in keys if decided[k]]
    if used:
        return False, f"{', '.join(used)} decided something in the base run {base_log}"
    for src, dst in ((base_table, out_table), (base_log, out_log)):
        with atomic_path(dst) as tmp:
            shutil.copyfile(src, tmp)
    return True, (
        f"{', '.join(keys)} decided nothing in the base run {base_table}: with any value "
        "the run is that run; copied it"
    )


def rerun_combos(scenario: Scenario) -> list[tuple[str, str]]:
    """The (strategy, motivation) pairs of the sweep that the scenario reruns: those its
    keys affect that a claim reads on some graph (:func:`claims_read`)."""
    from rliac.config import sweep_combos

    read = {(s, m) for _, s, m in claims_read(scenario.config)}
    return [
        (s, m)
        for s, m in sweep_combos(scenario.config)
        if (s, m) in read and scenario.reruns_run(s, m)
    ]


__all__ = [
    "AFFECTS",
    "BASE",
    "CONDITIONAL",
    "EVERY_RUN",
    "IAC_RUNS",
    "KEPT_KEYS",
    "NAME_PATTERN",
    "NO_RUN",
    "RERUNS",
    "RLIAC_RUNS",
    "OVERRIDABLE",
    "SECTIONS",
    "TOP_KEYS",
    "UNCERTAINTY_RUNS",
    "Runs",
    "Scenario",
    "ablation_base_table",
    "affects",
    "base_at_seeds",
    "base_runs",
    "build_scenario",
    "claims_read",
    "claims_table",
    "defined",
    "leaf_keys",
    "load_scenarios",
    "merge",
    "rerun_combos",
    "reuse_base_run",
    "run_table",
    "runs_affected_by",
    "scenario_dir",
    "scenario_runs",
    "scenario_seeds",
    "scenarios_to_run",
    "selected",
]
