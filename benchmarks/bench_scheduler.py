"""CPU time of Snakemake's own main process on a sweep of many small jobs, by scheduler.

The exploration sweep is hundreds of independent one-core jobs (1480 in the ablation),
each with the same 22 inputs (the graph, and the region tables and learning samples of
every sequence).  This script builds a throw-away workflow of that shape -- ``--jobs``
jobs that each read ``--inputs`` shared files and sleep ``--sleep`` seconds -- and runs
it with ``--cores 2`` under each scheduler setting, one after the other:

``ilp``             Snakemake's default (``--scheduler ilp``): the baseline;
``greedy``          ``--scheduler greedy``;
``greedy+sub20``    ``--scheduler greedy --scheduler-subsample 20``, what
                    ``profiles/default`` sets;
``..., 2 inputs``   the same with 2 inputs per job instead of ``--inputs``: what
                    bundling a job's inputs into fewer files would save;
``..., one timer``  the same with at most one re-evaluation timer pending
                    (:func:`rliac.scheduling.keep_one_reevaluation_timer`, what the
                    workflow applies).

It samples the main process's own CPU time (``/proc/<pid>/stat``, its children
excluded) until it exits and prints it with the wall time and the ratio to the
baseline's.  The jobs' own work is the same in every setting, so the difference is
Snakemake's scheduling.  Linux only (``/proc``).

    python benchmarks/bench_scheduler.py [--jobs 300] [--inputs 22] [--sleep 0.1]
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SNAKEFILE = """\
if config.get("one_timer"):
    import sys

    sys.path.insert(0, {src!r})
    import rliac.scheduling

    rliac.scheduling.keep_one_reevaluation_timer()

N = {jobs}
INPUTS = [f"in/{{i}}.txt" for i in range(int(config.get("inputs", {inputs})))]


rule all:
    input:
        expand("out/{{k}}.txt", k=range(N)),


rule make_input:
    output:
        "in/{{i}}.txt",
    shell:
        "echo {{wildcards.i}} > {{output}}"


rule job:
    input:
        INPUTS,
    output:
        "out/{{k}}.txt",
    shell:
        "sleep {sleep}; echo {{wildcards.k}} > {{output}}"
"""

SETTINGS = {
    "ilp": ["--scheduler", "ilp"],
    "greedy": ["--scheduler", "greedy"],
    "greedy+sub20": ["--scheduler", "greedy", "--scheduler-subsample", "20"],
    "greedy+sub20, 2 inputs": [
        "--scheduler", "greedy", "--scheduler-subsample", "20", "--config", "inputs=2"
    ],
    "greedy+sub20, one timer": [
        "--scheduler", "greedy", "--scheduler-subsample", "20", "--config", "one_timer=1"
    ],
}  # fmt: skip


def _own_cpu(pid: int) -> float | None:
    """User + system CPU seconds of process ``pid`` itself, or None once it is gone."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (FileNotFoundError, ProcessLookupError):
        return None
    # after the command name: state is field 3, utime 14 and stime 15 (1-based)
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def measure(workdir: Path, extra: list[str]) -> tuple[float, float]:
    """``(wall seconds, main-process CPU seconds)`` of one run of the workflow."""
    for name in ("out", ".snakemake"):
        shutil.rmtree(workdir / name, ignore_errors=True)
    cmd = [sys.executable, "-m", "snakemake", "--cores", "2", "--quiet", "all", *extra]
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        cmd, cwd=workdir, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )
    cpu = 0.0
    while proc.poll() is None:
        now = _own_cpu(proc.pid)
        if now is not None:
            cpu = now
        time.sleep(0.2)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"snakemake {' '.join(extra)} failed:\n{proc.stderr.read()[-2000:]}")
    return wall, cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--jobs", type=int, default=300)
    ap.add_argument("--inputs", type=int, default=22)
    ap.add_argument("--sleep", type=float, default=0.1)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="rliac-bench-scheduler-") as tmp:
        work = Path(tmp)
        src = str(Path(__file__).resolve().parents[1] / "src")
        (work / "Snakefile").write_text(SNAKEFILE.format(**vars(args), src=src))
        # the shared inputs first, so that every setting starts from the same state
        subprocess.run(
            [sys.executable, "-m", "snakemake", "--cores", "2", "--quiet", "all", "--until",
             "make_input"],
            cwd=work, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        results = {name: measure(work, extra) for name, extra in SETTINGS.items()}
    base = results["ilp"][1]
    print(
        f"{args.jobs} jobs x {args.inputs} inputs, sleep {args.sleep} s each, --cores 2; "
        f"load average {os.getloadavg()[0]:.2f}"
    )
    print(f"{'setting':<24} {'wall s':>8} {'main CPU s':>11} {'x ilp':>7}")
    for name, (wall, cpu) in results.items():
        print(f"{name:<24} {wall:8.1f} {cpu:11.2f} {cpu / base if base else float('nan'):7.2f}")


if __name__ == "__main__":
    main()
