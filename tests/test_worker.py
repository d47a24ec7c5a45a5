"""The warm worker (rliac.worker): a job it runs is the job run in its own process, to the
byte; a killed job leaves no child and no output; bad input fails the job with its
message; the server goes when idle, never twice for the same code, and is used only when
the workflow runs its jobs on this machine."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
import pytest

import rliac.worker as worker

from .conftest import REPO, copy_run, run_snakemake

SRC = REPO / "src"
PARAMS = {
    # the graph's own travel times (a test below changes them in the file)
    "simulation": {"time_budget_s": 40.0, "travel_times": "distance"},
    "learner": {"n_estimators": 4, "trees_per_update": 2},
    "progress": {},
    "planner": {"episodes": 20, "horizon_s": 50.0},
}


def _job(paths: dict, out: Path, strategy="rnd", motivation="progress", **changes) -> dict:
    kwargs = dict(
        graph_path=paths["graph"],
        frames_paths=paths["frames"],
        centroids_paths=paths["centroids"],
        samples_paths=paths["samples"],
        strategy=strategy,
        motivation=motivation,
        seed=3,
        out_table=str(out.with_suffix(".tsv")),
        out_log=str(out.with_suffix(".mcap")),
        **PARAMS,
    )
    kwargs.update(changes)
    return kwargs


def _direct(kwargs: dict) -> None:
    """The job in a fresh process of its own, as the workflow runs it without a worker."""
    code = (
        f"import sys; sys.path.insert(0, {str(SRC)!r})\n"
        "from rliac.explore.jobs import simulate_job\n"
        f"simulate_job(**{kwargs!r})"
    )
    subprocess.run([sys.executable, "-c", code], check=True, env=_clean_env())


def _clean_env() -> dict:
    return {k: v for k, v in os.environ.items() if not k.startswith("RLIAC_WARM_WORKER")}


def _wait(predicate, timeout: float = 30.0) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return predicate()


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.fixture
def sockets():
    """A socket folder of the test's own, with a short path (a Unix socket's path has at
    most 107 bytes)."""
    d = Path(tempfile.mkdtemp(prefix="rliac-w-", dir="/tmp"))
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture
def server(sockets, monkeypatch):
    """A warm worker for this checkout, in a socket folder of the test's own; yields its
    socket path, and stops the server afterwards."""
    d = sockets
    monkeypatch.setenv(worker.ENV, "1")
    monkeypatch.setenv(worker.DIR_ENV, str(d))
    monkeypatch.setenv(worker.IDLE_ENV, "120")
    key = worker.worker_key()
    path = d / f"{key}.sock"
    worker.start_server(key)
    assert _wait(path.exists), (d / f"{key}.sock.log").read_text()
    yield path
    pids = [int(line.split()[2]) for line in _server_log(path) if " up on " in line]
    for pid in pids:
        try:
            os.kill(pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
    assert _wait(lambda: not any(_alive(p) for p in pids), 10)


def _server_log(path: Path) -> list[str]:
    log = path.with_name(path.name + ".log")
    return log.read_text().splitlines() if log.exists() else []


def test_a_job_the_worker_runs_is_byte_identical_to_the_job_in_its_own_process(
    server, tiny_job_inputs, tmp_path
):
    """Two kinds of job in a row (each warmed up by the server first), then the first kind
    again: every table and MCAP log is the one a fresh process writes."""
    jobs = [
        ("rnd", "progress", 3),
        ("rliac_backward", "uncertainty", 5),
        ("rnd", "progress", 4),
    ]
    for strategy, motivation, seed in jobs:
        name = f"{strategy}-{motivation}-{seed}"
        w = _job(tiny_job_inputs, tmp_path / f"w-{name}", strategy, motivation, seed=seed)
        d = _job(tiny_job_inputs, tmp_path / f"d-{name}", strategy, motivation, seed=seed)
        log = tmp_path / f"w-{name}.log"
        assert worker.submit("simulate", w, str(log)) == 0, log.read_text()
        _direct(d)
        for key in ("out_table", "out_log"):
            assert Path(w[key]).read_bytes() == Path(d[key]).read_bytes(), (name, key)
        assert "run by the warm worker" in log.read_text()
        table = pd.read_csv(w["out_table"], sep="\t")
        assert table.time_s.iloc[-1] >= 40.0 and (table.action == "learn").any()


def test_killing_the_job_ends_its_child_and_leaves_no_output(server, tiny_job_inputs, tmp_path):
    client, child, runs, log = _start_long_job(tiny_job_inputs, tmp_path)
    time.sleep(0.5)  # well into the run
    client.send_signal(signal.SIGKILL)
    client.wait()
    assert _wait(lambda: not _alive(child), 10), "the child outlived its job"
    assert list(runs.iterdir()) == []  # no output, no temporary file
    assert "stopped (exit status 143)" in log.read_text()


def _start_long_job(paths: dict, tmp_path: Path) -> tuple[subprocess.Popen, int, Path, Path]:
    """A client running a job far longer than the test, and the pid of its child."""
    out = tmp_path / "runs" / "long"
    out.parent.mkdir()
    kwargs = _job(
        paths,
        out,
        simulation={"time_budget_s": 1e7, "max_actions": 10**7, "travel_times": "distance"},
    )
    log = tmp_path / "long.log"
    code = (
        f"import sys; sys.path.insert(0, {str(SRC)!r})\n"
        "from rliac.worker import submit\n"
        f"sys.exit(submit('simulate', {kwargs!r}, {str(log)!r}))"
    )
    client = subprocess.Popen([sys.executable, "-c", code])
    assert _wait(lambda: log.exists() and "child" in log.read_text())
    child = int(log.read_text().split("child ")[1].split(")")[0])
    assert _alive(child)
    return client, child, out.parent, log


def test_a_killed_job_ends_its_child_even_without_the_server(server, tiny_job_inputs, tmp_path):
    client, child, runs, log = _start_long_job(tiny_job_inputs, tmp_path)
    for line in _server_log(server):
        if " up on " in line:
            os.kill(int(line.split()[2]), signal.SIGKILL)
    time.sleep(0.3)
    assert _alive(child) and client.poll() is None  # the job goes on without the server
    client.send_signal(signal.SIGKILL)
    client.wait()
    assert _wait(lambda: not _alive(child), 10), "the child outlived its job"
    assert list(runs.iterdir()) == []
    assert "stopped (exit status 143)" in log.read_text()


def test_bad_input_fails_the_job_with_a_message_naming_the_file(
    server, tiny_job_inputs, tmp_path, capfd
):
    missing = str(tmp_path / "nowhere" / "room_1.npz")
    kwargs = _job(tiny_job_inputs, tmp_path / "bad", samples_paths=[missing])
    log = tmp_path / "bad.log"
    assert worker.submit("simulate", kwargs, str(log)) == 1
    assert missing in log.read_text()
    assert "rliac error" in capfd.readouterr().err
    assert not Path(kwargs["out_table"]).exists() and not Path(kwargs["out_log"]).exists()
    # the server is still up and runs the next job
    ok = _job(tiny_job_inputs, tmp_path / "ok")
    assert worker.submit("simulate", ok, str(tmp_path / "ok.log")) == 0


def test_a_second_server_for_the_same_code_leaves_at_once(server):
    before = server.stat().st_ino
    code = (
        f"import sys; sys.path.insert(0, {str(SRC)!r})\n"
        "from rliac.worker import serve, worker_key\n"
        "sys.exit(serve(worker_key()))"
    )
    proc = subprocess.run([sys.executable, "-c", code], timeout=30, check=False)
    assert proc.returncode == 0
    assert server.stat().st_ino == before  # still the first server's socket


def test_the_server_leaves_when_idle_and_removes_its_socket(sockets, monkeypatch):
    d = sockets
    monkeypatch.setenv(worker.DIR_ENV, str(d))
    monkeypatch.setenv(worker.IDLE_ENV, "1")
    key = worker.worker_key()
    worker.start_server(key)
    path = d / f"{key}.sock"
    assert _wait(path.exists)
    assert _wait(lambda: not path.exists(), 30)
    assert _wait(lambda: any(" down" in line for line in _server_log(path)), 10)


def test_without_the_variable_no_worker_is_asked_or_started(
    sockets, tmp_path, monkeypatch, tiny_job_inputs
):
    d = sockets
    monkeypatch.setenv(worker.DIR_ENV, str(d))
    monkeypatch.delenv(worker.ENV, raising=False)
    assert worker.submit("simulate", _job(tiny_job_inputs, tmp_path / "a"), None) is None
    monkeypatch.setenv(worker.ENV, "0")
    assert worker.submit("simulate", _job(tiny_job_inputs, tmp_path / "a"), None) is None
    time.sleep(0.5)
    assert list(d.iterdir()) == []


def test_a_socket_folder_others_may_enter_is_not_used(tmp_path, monkeypatch, tiny_job_inputs):
    d = tmp_path / "open"
    d.mkdir()
    d.chmod(0o755)
    monkeypatch.setenv(worker.DIR_ENV, str(d))
    monkeypatch.setenv(worker.ENV, "1")
    assert worker.socket_dir() is None
    assert worker.submit("simulate", _job(tiny_job_inputs, tmp_path / "a"), None) is None
    assert list(d.iterdir()) == []


def test_the_first_job_without_a_server_runs_itself_and_starts_one(
    sockets, tmp_path, monkeypatch, tiny_job_inputs
):
    d = sockets
    monkeypatch.setenv(worker.DIR_ENV, str(d))
    monkeypatch.setenv(worker.ENV, "1")
    monkeypatch.setenv(worker.IDLE_ENV, "1")
    assert worker.submit("simulate", _job(tiny_job_inputs, tmp_path / "a"), None) is None
    path = d / f"{worker.worker_key()}.sock"
    assert _wait(path.exists)
    assert _wait(lambda: not path.exists(), 30)  # and it leaves once idle


def test_the_key_changes_with_the_environment_of_numba(monkeypatch):
    monkeypatch.delenv("NUMBA_BOUNDSCHECK", raising=False)
    key = worker.worker_key()
    assert worker.worker_key() == key
    monkeypatch.setenv("NUMBA_BOUNDSCHECK", "1")
    assert worker.worker_key() != key


def test_the_workflow_turns_the_worker_on_only_for_jobs_on_this_machine(monkeypatch):
    # set, then deleted: monkeypatch restores only what it recorded, and the function
    # sets the variable in os.environ (left "0", it would turn the worker off for the
    # later tests of the session)
    monkeypatch.setenv(worker.ENV, "")
    monkeypatch.delenv(worker.ENV)
    worker.configure_environment(local_exec=True)
    assert os.environ[worker.ENV] == "1"
    worker.configure_environment(local_exec=False)
    assert os.environ[worker.ENV] == "0"
    monkeypatch.setenv(worker.ENV, "0")
    worker.configure_environment(local_exec=True)
    assert os.environ[worker.ENV] == "0"  # turned off by the user


def test_the_ci_subset_runs_by_the_worker_are_those_of_jobs_in_their_own_processes(
    ci_data, tmp_path, monkeypatch
):
    """The CI subset ran with the worker (the workflow's default on this machine); its
    exploration jobs rerun with RLIAC_WARM_WORKER=0 write the same bytes."""
    logs = sorted((ci_data / "results/ci/logs/simulate").rglob("*.log"))
    assert logs
    by_worker = [p for p in logs if "run by the warm worker" in p.read_text()]
    assert len(by_worker) >= len(logs) // 2, f"{len(by_worker)} of {len(logs)} by the worker"
    work = copy_run(ci_data, tmp_path / "work")
    runs = sorted((work / "results/ci/runs").rglob("*.tsv"))
    before = {p: p.read_bytes() for p in runs}
    before |= {p.with_suffix(".mcap"): p.with_suffix(".mcap").read_bytes() for p in runs}
    monkeypatch.setenv(worker.ENV, "0")
    proc = run_snakemake(
        work, "--cores", "2", "--configfile", str(REPO / "config/ci.yaml"),
        "--forcerun", "simulate", *[str(p.relative_to(work)) for p in runs],
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-4000:]
    for p, data in before.items():
        assert p.read_bytes() == data, p
    rerun_logs = sorted((work / "results/ci/logs/simulate").rglob("*.log"))
    assert not any("run by the warm worker" in p.read_text() for p in rerun_logs)


def test_arguments_json_cannot_carry_leave_the_job_to_its_own_process(
    server, tiny_job_inputs, tmp_path
):
    kwargs = _job(tiny_job_inputs, tmp_path / "a", simulation={"time_budget_s": {1.0}})
    assert worker.submit("simulate", kwargs, None) is None  # a set: not JSON
    assert not Path(kwargs["out_table"]).exists()
    assert worker.submit("no_such_task", _job(tiny_job_inputs, tmp_path / "b"), None) is None


def _digest(world) -> str:
    import hashlib

    import numpy as np

    graph, regions, evaluation = world
    h = hashlib.sha256(repr(graph).encode())
    for r in regions:
        for X, labels in r.frames:
            h.update(np.ascontiguousarray(X).tobytes() + np.ascontiguousarray(labels).tobytes())
        for X, y in r.train:
            h.update(np.ascontiguousarray(X).tobytes() + np.ascontiguousarray(y).tobytes())
    for key in sorted(evaluation):
        learner, X, truth = evaluation[key]
        h.update(repr((key, learner)).encode() + X.tobytes() + truth.tobytes())
    return h.hexdigest()


def test_a_run_only_reads_the_inputs_it_is_given(tiny_job_inputs, tmp_path):
    """What the server reads once and hands to every child: a run given it writes what a
    run that reads its own files writes, and leaves it as it was."""
    from rliac.explore.jobs import load_world, simulate_job

    p = tiny_job_inputs
    world = load_world(p["graph"], p["frames"], p["centroids"], p["samples"])
    before = _digest(world)
    for strategy, motivation in (("rliac_backward", "uncertainty"), ("iac", "progress")):
        given = _job(p, tmp_path / f"given-{strategy}", strategy, motivation)
        own = _job(p, tmp_path / f"own-{strategy}", strategy, motivation)
        simulate_job(**given, world=world)
        simulate_job(**own)
        for key in ("out_table", "out_log"):
            assert Path(given[key]).read_bytes() == Path(own[key]).read_bytes()
    assert _digest(world) == before


def test_the_server_reads_inputs_again_once_a_file_changed(server, tiny_job_inputs, tmp_path):
    p = tiny_job_inputs
    first = _job(p, tmp_path / "first")
    assert worker.submit("simulate", first, None) == 0
    graph = json.loads(Path(p["graph"]).read_text())
    for region in graph["regions"]:
        region["travel_time_s"]["stay"] = 3.0
    Path(p["graph"]).write_text(json.dumps(graph))
    by_worker = _job(p, tmp_path / "by-worker")
    own = _job(p, tmp_path / "own")
    assert worker.submit("simulate", by_worker, None) == 0
    _direct(own)
    assert Path(by_worker["out_table"]).read_bytes() == Path(own["out_table"]).read_bytes()
    assert Path(by_worker["out_table"]).read_bytes() != Path(first["out_table"]).read_bytes()


def test_a_socket_folder_too_deep_for_a_socket_is_not_used(tmp_path, monkeypatch, tiny_job_inputs):
    d = tmp_path.joinpath(*["deep" * 5] * 5)
    d.mkdir(parents=True, mode=0o700)
    monkeypatch.setenv(worker.DIR_ENV, str(d))
    monkeypatch.setenv(worker.ENV, "1")
    assert worker.submit("simulate", _job(tiny_job_inputs, tmp_path / "a"), None) is None
    time.sleep(0.5)
    assert list(d.iterdir()) == []  # no server started


def test_jobs_with_plugins_from_outside_the_package_run_in_their_own_process(
    server, tiny_job_inputs, tmp_path, monkeypatch
):
    """A server's key covers the package's own files, not modules named in RLIAC_PLUGINS."""
    monkeypatch.setenv("RLIAC_PLUGINS", "some_module_of_the_user")
    assert worker.submit("simulate", _job(tiny_job_inputs, tmp_path / "a"), None) is None
    monkeypatch.delenv("RLIAC_PLUGINS")
    assert worker.submit("simulate", _job(tiny_job_inputs, tmp_path / "b"), None) == 0
