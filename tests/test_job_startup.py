"""What an exploration job imports: every run is a process of its own, so the simulate
job's import chain stays free of what only other jobs need (the building and its figure,
image and MAT readers, the MCAP cache's protobuf, jsonschema until a section is checked)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

import rliac.config as rc

SRC = Path(__file__).resolve().parents[1] / "src"

HEAVY = (
    "jsonschema",
    "PIL",
    "scipy.io",
    "matplotlib",
    "google.protobuf",
    "mcap_protobuf",
    "foxglove_schemas_protobuf",
    "rliac.building",
)
"""Modules no exploration job needs (its MCAP log is written with ``mcap.writer`` and
JSON schemas, no protobuf)."""


def _loaded_after(code: str, modules: tuple[str, ...] = HEAVY) -> list[str]:
    """The modules of ``modules`` loaded after ``code`` runs in a fresh interpreter."""
    probe = (
        f"{code}\nimport json, sys\nprint(json.dumps([m for m in {modules!r} if m in sys.modules]))"
    )
    proc = subprocess.run(
        [sys.executable, "-c", probe],
        capture_output=True,
        text=True,
        env=dict(os.environ, PYTHONPATH=str(SRC)),
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_the_simulate_scripts_imports_load_none_of_the_heavy_modules():
    # what workflow/scripts/simulate.py imports when it runs the job itself
    code = "from rliac.explore.run_command import main\nfrom rliac.explore.jobs import simulate_job"
    assert _loaded_after(code) == []


def test_the_simulate_command_hands_a_run_to_the_worker_with_the_standard_library_only():
    """Before it runs a job itself, the command imports neither Snakemake (it is a shell
    command, not a script) nor the simulation's libraries."""
    code = "from rliac.explore.run_command import main, parse_request\nimport rliac.worker"
    libraries = ("snakemake", "numpy", "numba", "pandas", "yaml", "mcap")
    assert _loaded_after(code, ("rliac.explore.run_command", *libraries)) == [
        "rliac.explore.run_command"
    ]


def test_the_light_modules_stay_light():
    assert _loaded_after("import rliac.formats.cache") == []  # the mask encoding
    assert _loaded_after("import rliac.formats.frames") == []  # Intrinsics
    assert _loaded_after("import rliac.config") == []


def test_the_heavy_modules_still_come_when_used(tmp_path):
    """Moved imports still happen where they are needed (the graph job's building:
    tests/test_graph_job.py)."""
    import rliac.formats.cache as cache

    assert cache.FrameInfo.DESCRIPTOR.full_name == "rliac.FrameInfo"
    assert cache.FeatureMap.DESCRIPTOR.full_name == "rliac.FeatureMap"
    with pytest.raises(AttributeError, match="no attribute 'Nothing'"):
        cache.Nothing  # noqa: B018
    from rliac.formats.frames import read_rgb, write_rgb

    rgb = np.arange(4 * 5 * 3, dtype=np.uint8).reshape(4, 5, 3)
    write_rgb(tmp_path / "a.png", rgb)
    assert np.array_equal(read_rgb(tmp_path / "a.png"), rgb)


# --- one whole job in a fresh process ------------------------------------------------------


def test_a_whole_simulate_job_loads_none_of_the_heavy_modules(tmp_path, tiny_job_inputs):
    """A real run, reading its inputs and writing its table and MCAP log, as the rule
    runs it (the params are the schema's defaults, a short budget and a small forest)."""
    paths = tiny_job_inputs
    out = {"table": str(tmp_path / "seed0.tsv"), "log": str(tmp_path / "seed0.mcap")}
    code = f"""
from rliac.explore.jobs import simulate_job
p = {paths!r}
for strategy in ("rnd", "rliac_backward"):
    simulate_job(p["graph"], p["frames"], p["centroids"], p["samples"], strategy, "progress",
                 0, {{"time_budget_s": 40.0}}, {out["table"]!r}, {out["log"]!r},
                 learner={{"n_estimators": 4, "trees_per_update": 2}},
                 progress={{}}, planner={{"episodes": 20, "horizon_s": 50.0}})
"""
    assert _loaded_after(code) == ["jsonschema"]  # the run checks its sections
    table = pd.read_csv(out["table"], sep="\t")
    assert table.time_s.iloc[-1] >= 40.0 and (table.action == "learn").any()
    assert Path(out["log"]).read_bytes()[:8] == b"\x89MCAP0\r\n"


def test_the_schema_reads_the_same_with_the_c_loader():
    path = rc.schema_path()
    with open(path, encoding="utf-8") as fh:
        pure = yaml.load(fh, Loader=yaml.SafeLoader)
    assert json.dumps(rc.load_schema()) == json.dumps(pure)


def test_a_job_run_in_its_own_process_leaves_its_imports_to_no_collection():
    """Without the warm worker (a cluster's jobs, ``RLIAC_WARM_WORKER=0``) the command
    imports the simulation itself; the objects the imports made are frozen
    (``gc.freeze``), so that the garbage collector, on when the run starts, traverses
    only what the run makes."""
    code = """
import gc, json, logging
import rliac.explore.jobs as jobs
from rliac.explore.run_command import PATHS, REQUEST, run_request
seen = {}
def job(**kwargs):
    seen.update(enabled=gc.isenabled(), frozen=gc.get_freeze_count(),
                tracked=len(gc.get_objects()), kwargs=sorted(kwargs))
jobs.simulate_job = job
request = {key: None for key in REQUEST}
request["conditional"] = []
run_request(request, {key: key for key in PATHS}, None, logging.getLogger("probe"))
seen["kwargs"] = seen["kwargs"] == sorted([*PATHS, *REQUEST, "logger"])
print(json.dumps(seen))
"""
    proc = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(SRC), "RLIAC_WARM_WORKER": "0"},
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    seen = json.loads(proc.stdout.strip().splitlines()[-1])
    assert seen["kwargs"] and seen["enabled"]
    assert seen["frozen"] > 50_000  # numpy's, numba's, pandas' objects...
    assert seen["tracked"] < seen["frozen"] / 20  # ...and not those a collection visits
