"""Run logs: one simulated exploration run as an MCAP file that opens in Foxglove.

``results/<experiment>/runs/<graph>/<strategy>/<motivation>/seed<k>.mcap``, beside the
run table (:mod:`rliac.formats.runs`) of the same run.

File format
-----------
An MCAP file (header profile ``""``, library ``"rliac"``), zstd-compressed chunks, JSON
messages described by JSON schemas, on two channels:

``/robot/state`` (schema ``rliac.RobotState``)
    one message per row of the run table: ``step``, ``time_s``, ``frames``, ``action``,
    ``region``, ``learner``, ``corridor`` and ``error`` as in the run table, and
    ``x``, ``y``, the centroid of the region (m; 0, 0 for a region without one), so
    that Foxglove plots the robot's path.
``/progress/regions`` (schema ``rliac.RegionValues``)
    one message per plan of the strategy: ``time_s``, ``region`` (where the robot was),
    and the ``lp`` (learning progress) and ``motivation`` of every region, in region
    order, that the strategy saw; ``lp`` is empty in a run that measures no error
    (its motivation reads none, e.g. novelty) and ``motivation`` in a run whose
    strategy reads none (RND, RND+learn): such runs do not measure what nothing reads
    (:attr:`rliac.explore.motivations.Motivation.measures`).

and one metadata record, ``rliac.decided`` (:data:`DECIDED_METADATA`): for each
configuration choice that a run reads only under a condition
(:data:`rliac.scenarios.CONDITIONAL`), ``"true"`` if it decided anything in the run,
``"false"`` if the run would have been the same with any other value of it.

Every message's log and publish times are its ``time_s`` in nanoseconds (simulated
time), its sequence number its position on its channel.  Equal runs give
byte-identical files.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from rliac.atomic import atomic_path
from rliac.errors import DataError

__all__ = [
    "DECIDED_METADATA",
    "REGION_CHANNEL",
    "REGION_SCHEMA",
    "STATE_CHANNEL",
    "STATE_SCHEMA",
    "RunLog",
    "read_run_decided",
    "read_run_log",
    "write_run_log",
]

PathLike = str | os.PathLike[str]

STATE_CHANNEL = "/robot/state"
"""Topic of the robot's state after every action."""
REGION_CHANNEL = "/progress/regions"
"""Topic of the regions' learning progress and motivation at every plan."""
DECIDED_METADATA = "rliac.decided"
"""Name of the metadata record saying which conditional choices decided anything."""

STATE_SCHEMA: dict[str, Any] = {
    "type": "object",
    "properties": {
        "step": {"type": "integer"},
        "time_s": {"type": "number"},
        "frames": {"type": "integer"},
        "action": {"type": "string"},
        "region": {"type": "integer"},
        "learner": {"type": "integer"},
        "corridor": {"type": "integer"},
        "x": {"type": "number"},
        "y": {"type": "number"},
        "error": {"type": "number"},
    },
}
"""JSON schema ``rliac.RobotState`` of the messages on :data:`STATE_CHANNEL`."""

REGION_SCHEMA: dict[str, Any] = {
    "type": "object",
    "properties": {
        "time_s": {"type": "number"},
        "region": {"type": "integer"},
        "lp": {"type": "array", "items": {"type": "number"}},
        "motivation": {"type": "array", "items": {"type": "number"}},
    },
}
"""JSON schema ``rliac.RegionValues`` of the messages on :data:`REGION_CHANNEL`."""


def _ns(time_s: float) -> int:
    return int(round(float(time_s) * 1e9))


def write_run_log(
    path: PathLike,
    table,
    records: Iterable[Mapping[str, Any]],
    centroids: Sequence[tuple[float, float] | None],
    decided: Mapping[str, bool] | None = None,
) -> None:
    """Write the log of one run atomically.

    Parameters
    ----------
    path : path
        Destination ``.mcap``.
    table : pandas.DataFrame
        The run table (:mod:`rliac.formats.runs`): at least the columns ``step, time_s,
        frames, action, region, learner, corridor, error``.
    records : iterable of mapping
        The strategy's plans, each ``{"time_s", "region", "lp", "motivation"}``
        (:func:`rliac.explore.simulate.simulate`), JSON-serialisable.
    centroids : sequence of (x, y) or None
        Centroid of every region of the graph (m), by region index.
    decided : mapping of str to bool, optional
        Which conditional choices decided anything in the run (the run table's
        ``attrs["decided"]``, :func:`rliac.explore.simulate.simulate`); written as the
        :data:`DECIDED_METADATA` record (none when not given).
    """
    from mcap.writer import CompressionType, Writer

    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        w = Writer(fh, compression=CompressionType.ZSTD)
        w.start(profile="", library="rliac")
        state_schema = w.register_schema(
            name="rliac.RobotState", encoding="jsonschema", data=json.dumps(STATE_SCHEMA).encode()
        )
        lp_schema = w.register_schema(
            name="rliac.RegionValues",
            encoding="jsonschema",
            data=json.dumps(REGION_SCHEMA).encode(),
        )
        ch_state = w.register_channel(STATE_CHANNEL, "json", state_schema)
        ch_lp = w.register_channel(REGION_CHANNEL, "json", lp_schema)
        for seq, row in enumerate(table.itertuples(index=False)):
            c = centroids[int(row.region)] or (0.0, 0.0)
            msg = {
                "step": int(row.step),
                "time_s": float(row.time_s),
                "frames": int(row.frames),
                "action": str(row.action),
                "region": int(row.region),
                "learner": int(row.learner),
                "corridor": int(row.corridor),
                "x": float(c[0]),
                "y": float(c[1]),
                "error": float(row.error),
            }
            t = _ns(row.time_s)
            w.add_message(
                ch_state, log_time=t, publish_time=t, sequence=seq, data=json.dumps(msg).encode()
            )
        for seq, rec in enumerate(records):
            t = _ns(rec["time_s"])
            w.add_message(
                ch_lp, log_time=t, publish_time=t, sequence=seq, data=json.dumps(rec).encode()
            )
        if decided is not None:
            w.add_metadata(
                DECIDED_METADATA, {str(k): str(bool(v)).lower() for k, v in sorted(decided.items())}
            )
        w.finish()


@dataclass(frozen=True)
class RunLog:
    """The messages of a run log, in file order.

    Attributes
    ----------
    states : list of dict
        The messages of :data:`STATE_CHANNEL`, one per row of the run table.
    regions : list of dict
        The messages of :data:`REGION_CHANNEL`, one per plan.
    decided : dict of str to bool
        The :data:`DECIDED_METADATA` record ({} in a log without one).
    """

    states: list[dict[str, Any]]
    regions: list[dict[str, Any]]
    decided: dict[str, bool] = field(default_factory=dict)


def read_run_log(path: PathLike) -> RunLog:
    """Read a run log written by :func:`write_run_log`.

    Raises
    ------
    DataError
        If the file is missing, is not a readable MCAP file, or holds a message that
        is not a JSON object (naming the file).
    """
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    out: dict[str, list[dict[str, Any]]] = {STATE_CHANNEL: [], REGION_CHANNEL: []}
    try:
        with open(path, "rb") as fh:
            reader = make_reader(fh, validate_crcs=True)
            for _, channel, message in reader.iter_messages(log_time_order=False):
                if channel.topic not in out:
                    continue
                value = json.loads(message.data)
                if not isinstance(value, dict):
                    raise ValueError(f"a message on {channel.topic} is not a JSON object")
                out[channel.topic].append(value)
            decided = _decided(reader)
    except FileNotFoundError:
        raise DataError(f"{path}: run log does not exist") from None
    except (McapError, ValueError, EOFError) as exc:
        raise DataError(f"{path}: not a readable run log ({exc})") from None
    return RunLog(out[STATE_CHANNEL], out[REGION_CHANNEL], decided)


def _decided(reader) -> dict[str, bool]:
    """The :data:`DECIDED_METADATA` record of an open MCAP reader ({} if none);
    ValueError on a value other than ``"true"`` / ``"false"``."""
    out: dict[str, bool] = {}
    for record in reader.iter_metadata():
        if record.name != DECIDED_METADATA:
            continue
        for key, value in record.metadata.items():
            if value not in ("true", "false"):
                raise ValueError(f"{DECIDED_METADATA}: {key} = {value!r}, not true/false")
            out[key] = value == "true"
    return out


def read_run_decided(path: PathLike) -> dict[str, bool]:
    """The :data:`DECIDED_METADATA` record of a run log ({} if it has none), read from
    the file's summary without its messages.

    Raises
    ------
    DataError
        If the file is missing, is not a readable MCAP file, or the record holds a value
        other than ``"true"`` / ``"false"`` (naming the file).
    """
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    try:
        with open(path, "rb") as fh:
            return _decided(make_reader(fh))
    except FileNotFoundError:
        raise DataError(f"{path}: run log does not exist") from None
    except (McapError, ValueError, EOFError) as exc:
        raise DataError(f"{path}: not a readable run log ({exc})") from None
