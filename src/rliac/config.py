"""Configuration: loading, validation against the JSON schema, and derived values.

The schema (``workflow/schemas/config.schema.yaml``, also shipped in this package) is the
one place where a key, its type, range, default and description live.
:func:`load_config` reads configuration files as Snakemake does (``config/config.yaml``
first, the files merged onto it in order, :func:`merge_files`); :func:`validate_config`
fills the defaults and refuses unknown keys, wrong types, numbers that are not finite and
out-of-range values with a :class:`ConfigError` naming the key (``synthetic.rooms``).
The workflow validates with the same function (``workflow/rules/common.smk``), and the
parameter classes of the exploration (``SimulationParams``, ``PlannerParams``, the
learner, the progress tracker) take their values and defaults from their schema section
with :func:`section_values`, so that every refusal has the same form::

    config: unknown key 'planner.gama' (allowed here: behaviour, episodes, ...)
    config: invalid value for 'planner.gamma': 1.0 is greater than or equal to ...

Seeds: ``seed`` drives the perception stage's random choices (and the learnability
check and the claims' bootstrap), ``simulation_seed`` the exploration runs, whose
seeds :func:`run_seed` derives for the rules and the ``rliac`` command alike.
"""

from __future__ import annotations

import copy
import functools
import math
import re
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from rliac.errors import ConfigError
from rliac.formats.frames import Intrinsics

if TYPE_CHECKING:
    import jsonschema

SCHEMA_RESOURCE = "config.schema.yaml"

#: Names the schema's patterns describe, matched in full here: Python's ``$`` also
#: matches before a trailing newline, so the schema alone lets ``"ci\n"`` through.
NAME_PATTERNS = {
    "experiment": re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*"),
    "sequence": re.compile(r"[A-Za-z0-9_]+_[0-9]+"),
    "strategy": re.compile(r"[a-z][a-z0-9_]*"),
    "motivation": re.compile(r"[a-z][a-z0-9_]*"),
}
_CONTROL_RE = re.compile(r"[\x00-\x1f\x7f-\x9f]")


def schema_path() -> Path:
    """Path of the configuration schema shipped with the package."""
    return Path(str(resources.files("rliac.schemas").joinpath(SCHEMA_RESOURCE)))


def load_schema() -> dict[str, Any]:
    """The configuration schema (parsed once per version of the file; a copy)."""
    path = schema_path()
    return copy.deepcopy(_parsed_schema(str(path), path.stat().st_mtime_ns))


#: PyYAML's safe loader, in C where libyaml is there (the same document, ten times faster:
#: every exploration run reads the schema).
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@functools.lru_cache(maxsize=4)
def _parsed_schema(path: str, mtime_ns: int) -> dict[str, Any]:
    with open(path, encoding="utf-8") as fh:
        return yaml.load(fh, Loader=_SAFE_LOADER)


def _with_defaults(validator_class):  # the recipe of the jsonschema FAQ, as snakemake uses it
    from jsonschema import validators

    validate_properties = validator_class.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, schema):
        if isinstance(instance, dict):
            for name, subschema in properties.items():
                if "default" in subschema:
                    instance.setdefault(name, copy.deepcopy(subschema["default"]))
        yield from validate_properties(validator, properties, instance, schema)

    return validators.extend(validator_class, {"properties": set_defaults})


def key_of(error: jsonschema.ValidationError, prefix: str = "") -> str:
    """Dotted name of the configuration key an error is about (``dataset.archives[0].url``),
    after ``prefix`` if given (``scenarios.define.x`` for a scenario's merged configuration)."""
    parts: list[str] = [prefix] if prefix else []
    for p in error.absolute_path:
        if isinstance(p, int):
            parts.append(f"[{p}]")
        else:
            parts.append(("." if parts else "") + str(p))
    key = "".join(parts)
    if error.validator == "additionalProperties" and isinstance(error.instance, dict):
        allowed = set(error.schema.get("properties", {}))
        unknown = sorted(k for k in error.instance if k not in allowed)
        if unknown:
            key = ".".join(filter(None, [key, unknown[0]]))
    return key or "<top level>"


def describe_validation_error(
    error: jsonschema.ValidationError, source: str = "config", key_prefix: str = ""
) -> str:
    """One clear sentence naming the offending key (after ``key_prefix``, if given), what
    is wrong and what is allowed."""
    from jsonschema.exceptions import best_match

    error = best_match([error]) if error.context else error
    key = key_of(error, key_prefix)
    if error.validator == "additionalProperties":
        allowed = ", ".join(sorted(error.schema.get("properties", {})))
        return f"{source}: unknown key '{key}' (allowed here: {allowed})"
    if error.validator == "maxLength" and isinstance(error.instance, str):
        return (
            f"{source}: invalid value for '{key}': {len(error.instance)} characters, more "
            f"than the {error.validator_value} allowed (it names folders and files)"
        )
    return f"{source}: invalid value for '{key}': {error.message}"


def validate_config(
    config: dict[str, Any],
    source: str = "config",
    *,
    key_prefix: str = "",
    consistency: bool = True,
) -> dict[str, Any]:
    """Validate ``config`` in place, fill schema defaults, and return it.

    Raises :class:`ConfigError` naming the first offending key (after ``key_prefix``:
    ``scenarios.define.<name>`` for a scenario's merged configuration). With
    ``consistency`` (the default), :func:`check_consistency` follows.
    """
    check_replaced(config, source, key_prefix)
    _validate(config, load_schema(), source, key_prefix)
    if consistency:
        check_consistency(config, source)
    return config


def _is_integer(checker: Any, instance: Any) -> bool:
    """JSON Schema's ``integer``, without the numbers of a float type (``3.0``): a count
    the code uses as one (``range(rooms)``) must be an integer in the file."""
    return isinstance(instance, int) and not isinstance(instance, bool)


@functools.cache
def _validator_class():
    """Draft 2020-12 with the schema's defaults filled in and ``integer`` strict."""
    from jsonschema import Draft202012Validator, validators

    strict = validators.extend(
        Draft202012Validator,
        type_checker=Draft202012Validator.TYPE_CHECKER.redefine("integer", _is_integer),
    )
    return _with_defaults(strict)


def _validate(instance: Any, schema: dict[str, Any], source: str, key_prefix: str) -> None:
    """Fill ``schema``'s defaults into ``instance`` and raise the first error, if any."""
    validator = _validator_class()(schema)
    errors = sorted(validator.iter_errors(instance), key=lambda e: list(e.absolute_path))
    if errors:
        raise ConfigError(describe_validation_error(errors[0], source, key_prefix))


REPLACED: dict[tuple[str, ...], tuple[Any, str]] = {
    ("planner", "mode"): (
        "time_aware",
        "the time-aware planner is a method of its own, the strategy rliac_time_aware "
        "(add it to simulation.strategies); planner.mode only chooses how the paper's "
        "planner is computed (paper or exact), so that a strategy's name always says "
        "which method ran",
    ),
    ("planner", "learn_time_s"): (
        None,
        "the time of a learn action is simulation.learn_time_s, in the world and in the "
        "planner's simulated episodes alike",
    ),
}
"""Values that a configuration may no longer hold, ``key path -> (value, what replaced
it)``; :func:`check_replaced` refuses them with that sentence (``None`` as the value:
the key itself was replaced)."""


def check_replaced(config: Mapping[str, Any], source: str = "config", key_prefix: str = "") -> None:
    """Refuse the keys and values of :data:`REPLACED`, saying what replaced them."""
    for path, (value, instead) in REPLACED.items():
        node: Any = config
        for part in path[:-1]:
            node = node.get(part) if isinstance(node, Mapping) else None
        if not isinstance(node, Mapping) or path[-1] not in node:
            continue
        key = ".".join(filter(None, [key_prefix, *path]))
        if value is None:
            raise ConfigError(f"{source}: '{key}' is no longer a key: {instead}")
        if node[path[-1]] == value:
            raise ConfigError(
                f"{source}: invalid value for '{key}': {value!r} is refused: {instead}"
            )


def section_values(
    section: str, values: Mapping[str, Any] | None, *, source: str = "config"
) -> dict[str, Any]:
    """The keys of the configuration section ``section`` (``planner``) checked against
    its schema, every default filled in: what a parameter class is built from.

    ``values`` may be partial or ``None`` (every default). Raises :class:`ConfigError`
    naming ``section.key`` for an unknown key, a wrong type, a number that is not finite
    or a value out of range, in the form of :func:`validate_config`.
    """
    path = schema_path()
    schema = _parsed_schema(str(path), path.stat().st_mtime_ns)["properties"][section]
    if values is None:
        values = {}
    if not isinstance(values, Mapping):
        raise ConfigError(
            f"{source}: invalid value for '{section}': expected a mapping, "
            f"got {type(values).__name__}"
        )
    out = plain(values)
    for key, value in out.items():  # 3.0 from YAML or JSON is the integer 3
        sub = schema.get("properties", {}).get(key, {})
        types = sub.get("type") if isinstance(sub.get("type"), list) else [sub.get("type")]
        if "integer" in types and isinstance(value, float) and value.is_integer():
            out[key] = int(value)
    check_replaced({section: out}, source)
    _check_values(out, [section], source)
    _validate(out, schema, source, section)
    return out


def _key(parts: list[str | int]) -> str:
    """Dotted key of a path into the configuration (``dataset.archives[0].url``)."""
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else ("." if out else "") + str(p)
    return out or "<top level>"


def _check_values(value: Any, parts: list[str | int], source: str) -> None:
    """Refuse numbers that are not finite and text with control characters, anywhere."""
    if isinstance(value, dict):
        for k, v in value.items():
            _check_values(v, [*parts, str(k)], source)
    elif isinstance(value, list | tuple):
        for i, v in enumerate(value):
            _check_values(v, [*parts, i], source)
    elif isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(
            f"{source}: invalid value for '{_key(parts)}': {value!r} is not a finite number"
        )
    elif isinstance(value, str) and _CONTROL_RE.search(value):
        raise ConfigError(
            f"{source}: invalid value for '{_key(parts)}': {value!r} contains a control "
            "character (a newline, tab, ...)"
        )


def _check_name(value: Any, kind: str, key: str, source: str) -> None:
    """Refuse a name that does not match :data:`NAME_PATTERNS` ``[kind]`` in full."""
    if not isinstance(value, str) or not NAME_PATTERNS[kind].fullmatch(value):
        raise ConfigError(
            f"{source}: invalid value for '{key}': {value!r} is not a valid {kind} name "
            f"(it must match {NAME_PATTERNS[kind].pattern} in full: no path separators, "
            "blanks or control characters)"
        )


def _registries(source: str) -> tuple[dict[str, Any], dict[str, Any]]:
    """The registered strategies and motivations, plugins included."""
    from rliac.explore.plugins import load_plugins
    from rliac.explore.progress import MOTIVATIONS
    from rliac.explore.strategies import STRATEGIES

    try:
        load_plugins()
    except Exception as exc:  # a plugin that does not import: name it, do not crash
        raise ConfigError(
            f"{source}: a strategy or motivation plugin could not be imported "
            f"(src/rliac/explore/strategy_*.py, motivation_*.py, or the modules named in "
            f"the environment variable RLIAC_PLUGINS): {type(exc).__name__}: {exc}"
        ) from None
    return STRATEGIES, MOTIVATIONS


def _check_registered(config: dict[str, Any], source: str) -> None:
    """Every strategy and motivation the configuration names must be registered."""
    sim = config["simulation"]
    fig6 = config.get("results", {}).get("fig6") or {}
    strategies = [(f"simulation.strategies[{i}]", s) for i, s in enumerate(sim["strategies"])]
    strategies.append(("simulation.motivation_strategy", sim["motivation_strategy"]))
    motivations = [(f"simulation.motivations[{i}]", m) for i, m in enumerate(sim["motivations"])]
    if "strategy" in fig6:
        strategies.append(("results.fig6.strategy", fig6["strategy"]))
    if "motivation" in fig6:
        motivations.append(("results.fig6.motivation", fig6["motivation"]))
    for kind, named in (("strategy", strategies), ("motivation", motivations)):
        for key, name in named:
            _check_name(name, kind, key, source)
    known_strategies, known_motivations = _registries(source)
    for kind, named, known, stem in (
        ("strategy", strategies, known_strategies, "strategy"),
        ("motivation", motivations, known_motivations, "motivation"),
    ):
        for key, name in named:
            if name not in known:
                raise ConfigError(
                    f"{source}: invalid value for '{key}': unknown {kind} {name!r} (known: "
                    f"{', '.join(sorted(known))}; a new one is a file "
                    f"src/rliac/explore/{stem}_<name>.py or a module named in RLIAC_PLUGINS)"
                )


def _check_building(config: dict[str, Any], source: str) -> None:
    """Refuse a building that cannot be made: it needs rooms and a corridor, and the
    rooms and doors of ``building`` must be rooms of the experiment."""
    ds = config["dataset"]
    if ds["source"] == "synthetic":
        if config["synthetic"]["corridor_sequences"] < 1:
            raise ConfigError(
                f"{source}: invalid value for 'synthetic.corridor_sequences': the building "
                "needs a corridor, so at least 1 corridor sequence"
            )
    elif not ds.get("corridor_sequences"):
        raise ConfigError(
            f"{source}: 'dataset.corridor_sequences' must list the RGB-D Scenes sequences "
            "with nothing salient that make the building's corridor (e.g. [background_1]) "
            "when dataset.source is 'rgbd-scenes'"
        )
    rooms = [seq for _, seq, role in sequences(config) if role == "room"]
    if not rooms:
        raise ConfigError(f"{source}: the building has no room (no room sequence)")
    building = config.get("building") or {}
    listed = rooms
    if building.get("rooms"):
        listed = []
        for i, room in enumerate(building["rooms"]):
            seq = room.get("sequence")
            if seq not in rooms:
                raise ConfigError(
                    f"{source}: invalid value for 'building.rooms[{i}].sequence': {seq!r} is "
                    f"not a room sequence of the experiment ({', '.join(rooms)})"
                )
            name = room.get("name")
            if name is not None and (not name or any(c in name for c in "/\\")):
                raise ConfigError(
                    f"{source}: invalid value for 'building.rooms[{i}].name': {name!r} "
                    "(a room's name must be non-empty, without path separators)"
                )
            listed.append(seq)
    for i, door in enumerate(building.get("doors") or []):
        for seq in door:
            if seq not in listed:
                raise ConfigError(
                    f"{source}: invalid value for 'building.doors[{i}]': {seq!r} is not a "
                    f"room of the building ({', '.join(listed)})"
                )


def check_consistency(config: dict[str, Any], source: str = "config") -> None:
    """Checks that the schema cannot express: finite numbers, names matched in full,
    strategies and motivations that exist, a building that can be made, keys that
    depend on each other, and every scenario of ``scenarios.define`` merged and validated
    (:mod:`rliac.scenarios`).  Raises :class:`ConfigError` naming the key."""
    _check_values(config, [], source)
    _check_name(config["experiment"], "experiment", "experiment", source)
    ds = config["dataset"]
    if ds["source"] == "synthetic":
        for key in ("root", "room_sequences", "corridor_sequences"):
            if ds.get(key) is not None:
                raise ConfigError(
                    f"{source}: 'dataset.{key}' is only used with dataset.source "
                    f"'rgbd-scenes' (here: 'synthetic'); remove it"
                )
    else:
        if not ds.get("room_sequences"):
            raise ConfigError(
                f"{source}: 'dataset.room_sequences' must list the RGB-D Scenes sequences "
                f"used as rooms (e.g. [desk_1, table_1]) when dataset.source is 'rgbd-scenes'"
            )
        if ds.get("root") is None and not ds.get("archives"):
            raise ConfigError(
                f"{source}: set 'dataset.root' to an extracted RGB-D Scenes v1 folder, or "
                f"'dataset.archives' to the archives to download"
            )
        for key in ("room_sequences", "corridor_sequences"):
            for i, seq in enumerate(ds.get(key) or []):
                _check_name(seq, "sequence", f"dataset.{key}[{i}]", source)
        seqs = list(ds["room_sequences"]) + list(ds.get("corridor_sequences") or [])
        dup = sorted({s for s in seqs if seqs.count(s) > 1})
        if dup:
            raise ConfigError(f"{source}: sequences listed twice in 'dataset': {', '.join(dup)}")
        if ds.get("root") is None and Path(ds["download_dir"]).name in ("", ".", ".."):
            raise ConfigError(
                f"{source}: invalid value for 'dataset.download_dir': "
                f"{ds['download_dir']!r} must name a folder of its own (e.g. "
                "resources/rgbd-scenes-v1)"
            )
    _check_building(config, source)
    _check_registered(config, source)
    stand_in = config.get("results", {}).get("stand_in") or {}
    known = _registries(source)[0] if stand_in else {}
    for named, read in stand_in.items():
        key = f"results.stand_in.{named}"
        for what, name in (("key", named), ("value for", read)):
            if name not in known:
                raise ConfigError(
                    f"{source}: invalid {what} '{key}': unknown strategy {name!r} (known: "
                    f"{', '.join(sorted(known))})"
                )
        if named == read:
            raise ConfigError(
                f"{source}: invalid value for '{key}': a strategy cannot stand in for itself"
            )
    if config.get("results", {}).get("claim_seeds"):
        from rliac.analysis.claims import ClaimParams, check_claim_seeds

        try:
            params = ClaimParams.from_config(
                config["simulation"], config["results"], config.get("seed", 0)
            )
            check_claim_seeds(params, config["simulation"]["graphs"])
        except ConfigError as e:
            raise ConfigError(f"{source}: {e}") from None
    fig6 = config.get("results", {}).get("fig6")
    if fig6:
        sim = config["simulation"]
        combo = (fig6["strategy"], fig6["motivation"])
        if fig6["graph"] not in sim["graphs"]:
            raise ConfigError(
                f"{source}: 'results.fig6.graph' is {fig6['graph']!r}, which is not in "
                f"simulation.graphs {sim['graphs']}"
            )
        if combo not in sweep_combos(config):
            raise ConfigError(
                f"{source}: 'results.fig6' asks for strategy {combo[0]!r} with motivation "
                f"{combo[1]!r}, which the sweep does not run (see simulation.strategies, "
                "simulation.motivations and simulation.motivation_strategy)"
            )
    scenarios = config.get("scenarios") or {}
    if scenarios.get("define") or scenarios.get("run"):
        from rliac.scenarios import load_scenarios

        load_scenarios(config, source)  # each scenario merged and validated


def sweep_combos(config: dict[str, Any]) -> list[tuple[str, str]]:
    """The (strategy, motivation) pairs of the sweep: every strategy with learning
    progress, and the motivation strategy (RL-IAC backward) with every other intrinsic
    motivation."""
    sim = config["simulation"]
    return [(s, "progress") for s in sim["strategies"]] + [
        (sim["motivation_strategy"], m) for m in sim["motivations"] if m != "progress"
    ]


SWEEP_KEYS = ("graphs", "seeds", "first_seed", "strategies", "motivations", "motivation_strategy")
"""The keys of ``simulation`` that say which runs the sweep makes, not how one run goes:
a run's graph, strategy, motivation and number are its own (its path), so none of these
changes it."""


def run_section(simulation: Mapping[str, Any]) -> dict[str, Any]:
    """``simulation`` without :data:`SWEEP_KEYS`: what one run reads of it, and so what a
    run's rule records as its parameters. Adding seeds, graphs or strategies to a sweep
    then makes only the new runs; a run is rerun only when a key it reads changes."""
    return {k: v for k, v in simulation.items() if k not in SWEEP_KEYS}


RUN_SEED_STRIDE = 100003
"""Run seeds of two values of ``simulation_seed`` are this far apart (a prime, larger
than any number of runs), so they never share a run."""


def run_seed(config: Mapping[str, Any], run: int) -> int:
    """The seed of run number ``run`` of the sweep (the ``k`` of ``seed<k>.tsv``):
    ``simulation_seed * 100003 + run``, what the workflow's ``simulate`` rule and
    ``rliac simulate --seed K`` both pass to the run (for the default
    ``simulation_seed`` 0, the run's number itself)."""
    if isinstance(run, bool) or not isinstance(run, int) or run < 0:
        raise ConfigError(f"a run's number must be an integer >= 0, got {run!r}")
    return int(config["simulation_seed"]) * RUN_SEED_STRIDE + run


def default_config_path() -> Path | None:
    """``config/config.yaml`` of the workflow: the file the Snakefile's ``configfile:``
    names, in the checkout this package lives in (an editable install), else in the
    working directory; ``None`` if neither has one."""
    checkout = Path(__file__).resolve().parents[2]
    for root in (checkout, Path.cwd()):
        path = root / "config" / "config.yaml"
        if (root / "Snakefile").is_file() and path.is_file():
            return path
    return None


def _read_file(path: Path) -> dict[str, Any]:
    """One configuration file, read by Snakemake's own reader (JSON, or YAML)."""
    from snakemake.common.configfile import load_configfile
    from snakemake_interface_common.exceptions import WorkflowError

    if not path.is_file():
        raise ConfigError(f"configuration file not found: {path}")
    try:
        data = load_configfile(path)
    except WorkflowError as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        if "keys at top level" in msg:
            msg = "expected a mapping of keys at the top level"
        raise ConfigError(f"{path}: {msg}") from None
    except Exception as exc:  # yaml errors that Snakemake's reader lets through
        raise ConfigError(f"{path}: not valid YAML: {exc}") from None
    return plain(data)


def merge_files(
    paths: Sequence[str | Path], *, base: str | Path | None | bool = True
) -> dict[str, Any]:
    """The configuration Snakemake runs for ``snakemake --configfile PATHS...``: the
    Snakefile's ``configfile:`` (``base``; ``True``: :func:`default_config_path`,
    ``None`` or ``False``: none), then the files in order, merged by Snakemake's own
    ``update_config`` (mappings key by key, any other value replaced), keys in the order
    Snakemake gives them: it starts from the command line's files and merges the base
    into them before merging them again, so their keys come first. Not validated."""
    import copy

    from snakemake.utils import update_config

    if base is True:
        base = default_config_path()
    overwrite: dict[str, Any] = {}
    for path in paths:
        update_config(overwrite, _read_file(Path(path)))
    config: dict[str, Any] = copy.deepcopy(overwrite)
    if base:
        update_config(config, _read_file(Path(base)))
    update_config(config, overwrite)
    return config


def load_config(
    paths: str | Path | Sequence[str | Path] = (), *, base: str | Path | None | bool = True
) -> dict[str, Any]:
    """The validated configuration, every default filled in, that Snakemake runs for
    ``snakemake --configfile PATHS...`` (:func:`merge_files`): ``rliac config check``
    and every ``--config`` of the ``rliac`` command see exactly what the workflow runs.
    Errors name the last file given (or the base)."""
    if isinstance(paths, str | Path):
        paths = [paths]
    paths = [Path(p) for p in paths]
    config = merge_files(paths, base=base)
    source = str(paths[-1]) if paths else str(base if base is not True else "config")
    return validate_config(config, source=source)


def intrinsics(config: dict[str, Any]) -> Intrinsics:
    """Camera intrinsics of the experiment's frames.

    ``camera`` if given; otherwise the dataset's (f = 570.3 px, centre (319.5, 239.5) at
    640x480), scaled to the synthetic resolution for the synthetic source.
    """
    base = Intrinsics.rgbd_scenes()
    if config["dataset"]["source"] == "synthetic":
        syn = config["synthetic"]
        base = base.scaled(syn["width"], syn["height"])
    cam = config.get("camera")
    if cam:
        return Intrinsics(
            fx=cam["fx"],
            fy=cam["fy"],
            cx=cam["cx"],
            cy=cam["cy"],
            width=base.width,
            height=base.height,
        )
    return base


def sequences(config: dict[str, Any]) -> list[tuple[str, str, str]]:
    """``[(scene, sequence, role)]`` of the experiment, role ``room`` or ``corridor``.

    Rooms first, in configuration order, then corridor sequences.
    """
    ds = config["dataset"]
    if ds["source"] == "synthetic":
        syn = config["synthetic"]
        rooms = [(f"room{r}", f"room{r}_1", "room") for r in range(1, syn["rooms"] + 1)]
        corridor = [
            ("background", f"background_{k}", "corridor")
            for k in range(1, syn["corridor_sequences"] + 1)
        ]
        return rooms + corridor
    out = [(scene_of(s), s, "room") for s in ds["room_sequences"]]
    out += [(scene_of(s), s, "corridor") for s in ds.get("corridor_sequences") or []]
    return out


def scene_of(sequence: str) -> str:
    """``kitchen_small_1`` -> ``kitchen_small`` (the scene is the name without its last ``_k``)."""
    scene, sep, k = sequence.rpartition("_")
    if not sep or not scene or not k.isdigit():
        raise ConfigError(f"sequence name '{sequence}' is not of the form <scene>_<k>")
    return scene


def write_config(path: str | Path, config: dict[str, Any]) -> None:
    """Write a configuration (every default filled in) as YAML, keys in schema order,
    atomically; :func:`load_config` reads it back to the same configuration."""
    from rliac.atomic import write_text

    text = (
        "# The configuration this experiment ran with, every default filled in.\n"
        "# Rerun it with: snakemake --cores 2 --configfile <this file>\n"
    )
    text += yaml.safe_dump(plain(config), sort_keys=False, allow_unicode=True)
    write_text(path, text)


def plain(value: Any) -> Any:
    """Snakemake's config objects as plain dicts and lists."""
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    return value
