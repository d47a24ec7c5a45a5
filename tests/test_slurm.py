"""The CI subset through the SLURM profile (profiles/slurm) on a real single-node SLURM
cluster on localhost (tools/local-slurm.sh): every job runs as a SLURM job, simulate and
perception jobs grouped as the profile says, the results are byte-identical to those of
the local run, and a job that fails inside SLURM fails the workflow with its log shown.

Needs root and apt-get (Debian's slurmctld, slurmd, slurm-client and munge); skipped
otherwise, or when the packages cannot be installed, unless ``RLIAC_REQUIRE_SLURM=1``
(set by ``.ci/run`` as root with apt-get), where each of these is a failure."""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import tempfile
from collections import Counter
from pathlib import Path

import pytest
import yaml

from .conftest import REPO, snakemake_cmd, tree_digest

pytestmark = pytest.mark.slow

SCRIPT = REPO / "tools" / "local-slurm.sh"
PROFILE = REPO / "profiles" / "slurm"
CI_CONFIG = REPO / "config" / "ci.yaml"
EXPERIMENT = yaml.safe_load(CI_CONFIG.read_text())["experiment"]
SKIP = ("logs/", "benchmarks/")
# the CI subset takes ~7.5 min through SLURM on 2 cores (~2.5 min locally)
RUN_TIMEOUT_S = 1800

SUBMITTED = re.compile(r"has been submitted with SLURM jobid (\d+) \(log: (\S+)\)")
TOP_RULE = re.compile(r"^(local)?rule (\w+):$", re.M)
GROUP_HEADER = re.compile(r"^\[[^\]]+\] Group job (\S+) \(jobs in lexicogr\. order\):$")
GROUP_MEMBER = re.compile(r"^    (?:local)?rule (\w+):$")


def _unavailable(reason: str) -> None:
    """Skip, or fail where the cluster is required to run (``RLIAC_REQUIRE_SLURM=1``)."""
    if os.environ.get("RLIAC_REQUIRE_SLURM") == "1":
        pytest.fail(f"RLIAC_REQUIRE_SLURM=1 but {reason}")
    pytest.skip(reason)


def _tail(text: str, n: int = 6000) -> str:
    return text[-n:]


def _script(*args: str, timeout: float) -> subprocess.CompletedProcess:
    return subprocess.run(
        ["bash", str(SCRIPT), *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        stdin=subprocess.DEVNULL,
    )


def _out(proc: subprocess.CompletedProcess) -> str:
    return (proc.stdout or "") + (proc.stderr or "")


def run_on_slurm(workdir: Path, *args: str) -> subprocess.CompletedProcess:
    """The workflow with the SLURM profile, under `timeout -k` (Snakemake takes SIGTERM
    as "let the running jobs finish"). Standard output and error together."""
    exe = snakemake_cmd()
    cmd = ["timeout", "-k", "10", str(RUN_TIMEOUT_S), *exe, "-s"]
    cmd += [str(REPO / "Snakefile"), "-d", str(workdir)]
    cmd += ["--workflow-profile", str(PROFILE), *args, "--configfile", str(CI_CONFIG)]
    env = dict(os.environ, PYTHONHASHSEED="0")
    # the jobs get this environment (sbatch --export=ALL): the same Python and snakemake
    env["PATH"] = os.pathsep.join([str(Path(exe[0]).parent), env.get("PATH", "")])
    return subprocess.run(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=env,
        stdin=subprocess.DEVNULL,
        timeout=RUN_TIMEOUT_S + 60,
    )


def job_stats(text: str) -> Counter:
    """Snakemake's "Job stats" table (jobs per rule) of a run's output."""
    m = re.search(r"^Job stats:\n.*\n-+\s+-+\n((?:.+\n)+?)total\s+(\d+)$", text, re.M)
    assert m, f"no job stats in the output:\n{_tail(text)}"
    stats = Counter({rule: int(n) for rule, n in (line.split() for line in m[1].splitlines())})
    assert sum(stats.values()) == int(m[2])
    return stats


def groups_of(text: str) -> list[tuple[str, list[str]]]:
    """Every group job of a run's output: (group, the rules of its jobs)."""
    groups: list[tuple[str, list[str]]] = []
    for line in text.splitlines():
        if m := GROUP_HEADER.match(line):
            groups.append((m[1], []))
        elif m := GROUP_MEMBER.match(line):
            assert groups, f"a grouped job outside of a group job: {line!r}"
            groups[-1][1].append(m[1])
    return groups


def declared_localrules() -> set[str]:
    """Rules that may run in the main process: the target rule and any `localrules:`."""
    names = {"all"}
    for path in [REPO / "Snakefile", *sorted((REPO / "workflow" / "rules").glob("*.smk"))]:
        for m in re.finditer(r"^localrules:\s*(.+)$", path.read_text(), re.M):
            names |= {n.strip() for n in m[1].split(",") if n.strip()}
    return names


@pytest.fixture(scope="module")
def slurm_cluster():
    """A SLURM cluster (slurmctld, slurmd, munged) on localhost for this module; the
    daemons are always stopped at the end."""
    if os.geteuid() != 0:
        _unavailable("a local SLURM cluster needs root (it installs packages, runs daemons)")
    if shutil.which("apt-get") is None:
        _unavailable("no apt-get: cannot install Debian's SLURM packages")
    if shutil.which("timeout") is None:
        _unavailable("no `timeout` command (coreutils)")
    inst = _script("install", timeout=900)
    if inst.returncode != 0:
        _unavailable(f"could not install SLURM (tools/local-slurm.sh install):\n{_out(inst)}")
    # not a pytest tmp dir: those are private to root, and munged and slurmctld run as
    # the users munge and slurm
    base = Path(tempfile.mkdtemp(prefix="rliac-slurm-", dir="/tmp"))
    base.chmod(0o755)
    try:
        start = _script("start", str(base), timeout=300)
        if start.returncode != 0:
            pytest.fail(f"tools/local-slurm.sh start failed:\n{_out(start)}")
        yield base
    finally:
        stop = _script("stop", str(base), timeout=300)
        shutil.rmtree(base, ignore_errors=True)
    assert stop.returncode == 0, f"tools/local-slurm.sh stop failed:\n{_out(stop)}"


@pytest.fixture(scope="module")
def slurm_run(slurm_cluster, tmp_path_factory):
    """The whole CI subset run through profiles/slurm: (working directory, output).
    Successful jobs keep their SLURM logs, to count them."""
    work = tmp_path_factory.mktemp("slurm-run")
    proc = run_on_slurm(work, "--slurm-keep-successful-logs")
    out = proc.stdout
    assert proc.returncode == 0, f"snakemake failed on SLURM ({proc.returncode}):\n{_tail(out)}"
    return work, out


def test_every_job_runs_as_a_slurm_job(slurm_run):
    work, out = slurm_run
    stats = job_stats(out)
    profile = yaml.safe_load((PROFILE / "config.yaml").read_text())
    group_of = profile.get("groups", {})
    components = profile.get("group-components", {})

    top = TOP_RULE.findall(out)
    local = [rule for is_local, rule in top if is_local]
    ungrouped = [rule for is_local, rule in top if not is_local]
    groups = groups_of(out)
    assert set(local) <= declared_localrules(), f"rules ran locally: {local}"

    # every job of the DAG ran exactly once: on its own, in a group, or as a local rule
    ran = Counter(ungrouped) + Counter(local)
    for _, members in groups:
        ran.update(members)
    assert ran == stats, f"jobs run {dict(ran)} != jobs planned {dict(stats)}"

    # grouping as the profile says
    for rule in ungrouped:
        assert rule not in group_of, f"{rule} is grouped in the profile but ran alone"
    for name, members in groups:
        assert all(group_of.get(r) == name for r in members), (name, members)
    for name in set(group_of.values()):
        instances = [members for g, members in groups if g == name]
        rules = [r for r, g in group_of.items() if g == name and r in stats]
        if not rules:
            continue
        if name in components:  # N independent jobs of one rule per SLURM job
            (rule,) = rules
            n = int(components[name])
            assert all(len(m) <= n for m in instances), [len(m) for m in instances]
            assert len(instances) == math.ceil(stats[rule] / n), (name, len(instances))
        else:  # one connected component, e.g. the perception jobs of one sequence
            for members in instances:
                assert sorted(members) == sorted(rules), (name, members)
            assert len(instances) == stats[rules[0]], (name, len(instances))

    # one SLURM job per ungrouped job and per group job, each with its own SLURM log
    submitted = SUBMITTED.findall(out)
    ids = [int(jobid) for jobid, _ in submitted]
    assert len(ids) == len(set(ids)) == len(ungrouped) + len(groups), (
        f"{len(ids)} SLURM jobs for {len(ungrouped)} jobs and {len(groups)} group jobs"
    )
    assert sum("/group_" in log for _, log in submitted) == len(groups)
    logs = sorted((work / ".snakemake" / "slurm_logs").rglob("*.log"))
    assert sorted(int(p.stem) for p in logs) == sorted(ids)
    for p in logs:
        assert "steps (100%) done" in p.read_text(errors="replace"), f"unfinished: {p}"


def test_results_equal_the_local_run(slurm_run, request):
    work, _ = slurm_run
    # asked for only now: a session fixture would otherwise run first, also when skipping
    ci_data = request.getfixturevalue("ci_data")
    here = tree_digest(work / "results" / EXPERIMENT, skip=SKIP)
    local = tree_digest(ci_data / "results" / EXPERIMENT, skip=SKIP)
    assert here, "no results"
    assert set(here) == set(local), sorted(set(here) ^ set(local))
    differ = sorted(k for k in here if here[k] != local[k])
    assert not differ, f"differ from the local run: {differ}"


def test_a_job_failing_on_slurm_fails_the_workflow(slurm_run, tmp_path):
    """A simulation whose input is unreadable only when the job reads it: Snakemake
    exits non-zero and shows the failed job's logs."""
    work = tmp_path / "work"
    shutil.copytree(slurm_run[0], work, symlinks=True)
    shutil.rmtree(work / ".snakemake" / "slurm_logs")
    results = work / "results" / EXPERIMENT
    samples = results / "samples" / "room1_1.npz"
    # truncated, but with its old mtime: nothing reruns for it, the DAG is unchanged
    st = samples.stat()
    with open(samples, "r+b") as fh:
        fh.truncate(st.st_size // 2)
    os.utime(samples, ns=(st.st_atime_ns, st.st_mtime_ns))
    run = Path("short/rnd/progress/seed0")
    (results / "runs" / run.with_suffix(".tsv")).unlink()

    proc = run_on_slurm(work)
    out = proc.stdout
    assert proc.returncode not in (0, 124, 137), f"exit status {proc.returncode}:\n{_tail(out)}"
    assert len(SUBMITTED.findall(out)) == 1, _tail(out)
    assert "Error in " in out, _tail(out)
    assert not (results / "runs" / run.with_suffix(".tsv")).exists()
    log = results / "logs" / "simulate" / run.with_suffix(".log")
    lines = [line for line in log.read_text().splitlines() if line.strip()]
    assert lines, f"empty log {log}"
    assert "room1_1.npz" in "\n".join(lines)
    for line in lines:
        assert line in out, f"log line not shown: {line!r}\n{_tail(out)}"
    # the SLURM log of the failed job is kept and shown too
    slurm_logs = list((work / ".snakemake" / "slurm_logs").rglob("*.log"))
    assert len(slurm_logs) == 1
    assert f"Logfile {slurm_logs[0]}" in out, _tail(out)


def test_a_missing_cluster_fails_where_it_is_required(monkeypatch):
    monkeypatch.delenv("RLIAC_REQUIRE_SLURM", raising=False)
    with pytest.raises(pytest.skip.Exception, match="no cluster here"):
        _unavailable("no cluster here")
    monkeypatch.setenv("RLIAC_REQUIRE_SLURM", "1")
    with pytest.raises(pytest.fail.Exception, match="RLIAC_REQUIRE_SLURM=1 but no cluster"):
        _unavailable("no cluster here")
