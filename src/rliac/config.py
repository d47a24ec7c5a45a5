"""Configuration: loading, validation against the JSON schema, and derived values.

The schema (``workflow/schemas/config.schema.yaml``, also shipped in this package) holds
every default.  :func:`load_config` and :func:`validate_config` fill the defaults and
refuse unknown keys, wrong types and out-of-range values with a :class:`ConfigError`
naming the key (``synthetic.rooms``).  The Snakefile validates with
``snakemake.utils.validate`` against the same file and turns its error into the same
message with :func:`describe_validation_error`.
"""

from __future__ import annotations

import copy
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import yaml
from jsonschema import Draft202012Validator, validators

from rliac.errors import ConfigError
from rliac.formats.frames import Intrinsics

SCHEMA_RESOURCE = "config.schema.yaml"


def schema_path() -> Path:
    """Path of the configuration schema shipped with the package."""
    return Path(str(resources.files("rliac.schemas").joinpath(SCHEMA_RESOURCE)))


def load_schema() -> dict[str, Any]:
    with open(schema_path(), encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def _with_defaults(validator_class):  # the recipe of the jsonschema FAQ, as snakemake uses it
    validate_properties = validator_class.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, schema):
        if isinstance(instance, dict):
            for name, subschema in properties.items():
                if "default" in subschema:
                    instance.setdefault(name, copy.deepcopy(subschema["default"]))
        yield from validate_properties(validator, properties, instance, schema)

    return validators.extend(validator_class, {"properties": set_defaults})


def key_of(error: jsonschema.ValidationError) -> str:
    """Dotted name of the configuration key an error is about (``dataset.archives[0].url``)."""
    parts: list[str] = []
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


def describe_validation_error(error: jsonschema.ValidationError, source: str = "config") -> str:
    """One clear sentence naming the offending key, what is wrong and what is allowed."""
    error = jsonschema.exceptions.best_match([error]) if error.context else error
    key = key_of(error)
    if error.validator == "additionalProperties":
        allowed = ", ".join(sorted(error.schema.get("properties", {})))
        return f"{source}: unknown key '{key}' (allowed here: {allowed})"
    return f"{source}: invalid value for '{key}': {error.message}"


def validate_config(config: dict[str, Any], source: str = "config") -> dict[str, Any]:
    """Validate ``config`` in place, fill schema defaults, and return it.

    Raises :class:`ConfigError` naming the first offending key.
    """
    schema = load_schema()
    validator = _with_defaults(Draft202012Validator)(schema)
    errors = sorted(validator.iter_errors(config), key=lambda e: list(e.absolute_path))
    if errors:
        raise ConfigError(describe_validation_error(errors[0], source))
    check_consistency(config, source)
    return config


def check_consistency(config: dict[str, Any], source: str = "config") -> None:
    """Checks that the schema cannot express (keys that depend on each other)."""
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
        seqs = list(ds["room_sequences"]) + list(ds.get("corridor_sequences") or [])
        dup = sorted({s for s in seqs if seqs.count(s) > 1})
        if dup:
            raise ConfigError(f"{source}: sequences listed twice in 'dataset': {', '.join(dup)}")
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


def sweep_combos(config: dict[str, Any]) -> list[tuple[str, str]]:
    """The (strategy, motivation) pairs of the sweep: every strategy with learning
    progress, and the motivation strategy (RL-IAC backward) with every other intrinsic
    motivation."""
    sim = config["simulation"]
    return [(s, "progress") for s in sim["strategies"]] + [
        (sim["motivation_strategy"], m) for m in sim["motivations"] if m != "progress"
    ]


def load_config(path: str | Path) -> dict[str, Any]:
    """Read a YAML configuration file, validate it and fill its defaults."""
    path = Path(path)
    try:
        with open(path, encoding="utf-8") as fh:
            config = yaml.safe_load(fh)
    except FileNotFoundError:
        raise ConfigError(f"configuration file not found: {path}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from None
    if not isinstance(config, dict):
        raise ConfigError(f"{path}: expected a mapping of keys at the top level")
    return validate_config(config, source=str(path))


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
    text += yaml.safe_dump(_plain(config), sort_keys=False, allow_unicode=True)
    write_text(path, text)


def _plain(value: Any) -> Any:
    """Snakemake's config objects as plain dicts and lists."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value
