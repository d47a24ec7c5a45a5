"""Start-up cost of one exploration job (``rule simulate``), against a baseline revision.

Every exploration run of the workflow is a Python process of its own, so what it pays
before and around the run (interpreter start, imports, reading the inputs, numba's first
calls, writing the outputs) is paid once per run.  In fresh processes this measures the
CPU time (user + system, of the whole process) of

(a) the imports of the job: what ``workflow/scripts/simulate.py`` imports, and
(b) one whole short job: the job's program run as Snakemake runs it, for one
    ``--strategy`` run of ``--budget`` simulated seconds: the command
    ``python workflow/scripts/simulate.py REQUEST --graph ... --log FILE`` of the rule's
    ``shell:``
    (:mod:`rliac.explore.run_command`), or, for a version whose rule ran it as a
    ``script:``, the script with a ``snakemake`` object holding the rule's inputs,
    outputs, params and log, after ``import snakemake.script`` (what Snakemake's
    preamble of a Python script imports first),

for this checkout and for the code of a baseline git revision (``--baseline``, default
``HEAD``: the last commit, exported with ``bench_simulation._export``), alternating the
two so that both see the same load, and prints the medians, the ratios now / baseline and
whether the two versions' outputs (run table and MCAP log) are byte-identical.  With
``--worker``, also (c) this checkout's whole job as the workflow runs it on this machine,
by the warm worker (:mod:`rliac.worker`; the CPU of the job's process plus that of the
worker's child, from the job's log), and whether its outputs are those of (b).  The
inputs are the graph, region tables and samples of a finished experiment
(``--results``/``--experiment``, e.g. ``--results /path/to/results``); without one it
makes a tiny building of its own (3 rooms of 2 regions and a corridor, random learnable
samples).  Each version runs once unmeasured first, so that numba's cache of its
compiled kernels exists (the cache lives beside each version's sources).

    python benchmarks/bench_job_startup.py [--results DIR] [--experiment default]
        [--graph short] [--strategy rnd] [--budget 100] [--repeats 5] [--baseline REV]
        [--worker]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_simulation import DEFAULT_CONFIG, REPO, _export  # noqa: E402

SCRIPT = "workflow/scripts/simulate.py"
IMPORTS = {
    "command": "from rliac.explore.run_command import main\n"
    "from rliac.explore.jobs import simulate_job",
    "script": "import snakemake.script\n"
    "from rliac.explore.jobs import simulate_job\nfrom rliac.logs import run_script",
}
"""What the job imports when it runs the run itself (besides ``sys`` and ``pathlib``),
by the rule's kind of job: a command, or a Snakemake script (with its preamble's
import)."""

FLOOR = "import numpy, numba, pandas"
"""The third-party imports of the job that its own code cannot avoid (numba runs the
kernels; the run table is a pandas frame).  scikit-learn is not among them: the learner
keeps scikit-learn's estimator contract without importing it (see
``rliac.explore.learner``)."""


def _config_worker(config: str, budget: float) -> None:
    """Print the rule's params (the sections the rule passes) as JSON."""
    from rliac.config import load_config

    cfg = load_config([config])
    sim = dict(cfg["simulation"], time_budget_s=budget)
    params = {k: cfg[k] for k in ("learner", "progress", "planner")}
    print(json.dumps({"simulation": sim, **params}))


def _import_worker(code: str) -> None:
    import time

    exec(code, {})
    print(json.dumps({"in_process_s": time.process_time(), "modules": sorted(sys.modules)}))


def _job_worker(spec_path: str) -> None:
    """Run a workflow script as Snakemake does, with the rule's ``snakemake`` object
    (for a version whose rule ran the job as a ``script:``)."""
    import runpy
    from types import SimpleNamespace as NS

    import snakemake.script  # noqa: F401  (Snakemake's preamble of every Python script)

    spec = json.loads(Path(spec_path).read_text())
    smk = NS(
        input=NS(**spec["input"]),
        output=NS(**spec["output"]),
        params=NS(**spec["params"]),
        wildcards=NS(**spec["wildcards"]),
        log=[spec["log"]],
        scriptdir=spec["scriptdir"],
    )
    runpy.run_path(spec["script"], init_globals={"snakemake": smk}, run_name="__main__")


def _tiny_inputs(dest: Path) -> dict[str, list[str] | str]:
    """A tiny building written with this checkout's writers: 3 rooms, 2 regions each,
    the corridor between them; 24 frames a sequence, each a 10 x 10 grid of cells whose
    saliency follows feature 0 (learnable)."""
    import numpy as np
    import pandas as pd

    from rliac.formats.graph import graph_from_dict, write_graph
    from rliac.formats.regions import RegionTable, write_regions
    from rliac.formats.samples import Samples, write_samples

    rng = np.random.default_rng(0)
    seqs = ["ra_1", "rb_1", "rc_1", "corr_1"]
    n_frames, cells = 24, 100
    paths: dict[str, list[str] | str] = {"frames": [], "centroids": [], "samples": []}
    for seq in seqs:
        feats = rng.integers(0, 256, (n_frames, cells, 39), dtype=np.uint8)
        truth = np.where(feats[:, :, 0] > 160, 255, 0).astype(np.uint8)
        if seq.startswith("corr"):
            truth[:] = 0
        seg = truth.copy()
        seg[rng.random(seg.shape) < 0.3] = 128
        s = Samples(
            frames=np.arange(1, n_frames + 1),
            features=feats,
            segmentation=seg,
            groundtruth=truth,
            meta={"sequence": seq, "role": "corridor" if seq.startswith("corr") else "room"},
        )
        frames = np.arange(1, n_frames + 1)
        f = pd.DataFrame(
            {
                "sequence": seq,
                "frame": frames,
                "region": (frames > n_frames // 2).astype(int),
                "role": np.where(frames % 4 == 0, "eval", "train"),
            }
        )
        c = pd.DataFrame(
            {
                "sequence": seq,
                "region": [0, 1],
                "x_m": [0.0, 1.0],
                "y_m": [0.0, 0.0],
                "theta_rad": [0.0, 0.0],
                "frames": [12, 12],
                "train_frames": [9, 9],
                "eval_frames": [3, 3],
            }
        )
        for key, suffix in (("frames", "_regions.tsv"), ("centroids", "_centroids.tsv")):
            paths[key].append(str(dest / f"{seq}{suffix}"))
        paths["samples"].append(str(dest / f"{seq}.npz"))
        write_regions(paths["frames"][-1], paths["centroids"][-1], RegionTable(f, c))
        write_samples(paths["samples"][-1], s)
    # a row: ra0 ra1 - corr0 corr1 - rb0 rb1 - rc0 rc1 (corridor regions in the middle)
    order = [("ra_1", 0, 0), ("ra_1", 1, 0), ("corr_1", 0, 3), ("corr_1", 1, 3)]
    order += [("rb_1", 0, 1), ("rb_1", 1, 1), ("rc_1", 0, 2), ("rc_1", 1, 2)]
    regions = []
    for i, (seq, region, learner) in enumerate(order):
        nb = {"up": None, "down": None, "left": i - 1 if i else None}
        nb["right"] = i + 1 if i + 1 < len(order) else None
        tt = {k: (4.0 if v is not None else None) for k, v in nb.items()}
        regions.append(
            {
                "id": i,
                "learner": learner,
                "corridor": seq.startswith("corr"),
                "centroid": [float(i), 0.0],
                "neighbours": nb,
                "travel_time_s": {**tt, "stay": 2.0},
                "frames": {"sequence": seq, "region": region},
            }
        )
    names = ["ra", "rb", "rc", "corridor"]
    learners = [{"id": i, "name": n, "corridor": n == "corridor"} for i, n in enumerate(names)]
    graph = graph_from_dict(
        {
            "regions": regions,
            "learners": learners,
            "variant": "short",
            "speed_m_s": 0.25,
            "learn_time_s": 1.0,
            "meta": {},
        }
    )
    paths["graph"] = str(dest / "graph.json")
    write_graph(paths["graph"], graph)
    return paths


def _experiment_inputs(res: Path, graph: str) -> dict[str, list[str] | str]:
    regions = sorted((res / "perception" / "regions").glob("*_regions.tsv"))
    seqs = [p.name[: -len("_regions.tsv")] for p in regions]
    return {
        "graph": str(res / "graphs" / f"{graph}.json"),
        "frames": [str(p) for p in regions],
        "centroids": [
            str(p.with_name(f"{s}_centroids.tsv")) for p, s in zip(regions, seqs, strict=True)
        ],
        "samples": [str(res / "samples" / f"{s}.npz") for s in seqs],
    }


def _env(src: Path) -> dict[str, str]:
    env = dict(os.environ, NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1", PYTHONHASHSEED="0")
    env["PYTHONPATH"] = str(src)
    return env


def _child(cmd: list[str], src: Path, **env: str) -> tuple[float, str]:
    """Run ``cmd`` (with the environment variables ``env`` added); return its CPU seconds
    (user + system, whole process) and stdout."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    proc = subprocess.run(cmd, env=_env(src) | env, capture_output=True, text=True, cwd=src.parent)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"benchmark child failed ({src}):\n{proc.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, proc.stdout


class Version:
    """One version of the code: its ``src``, its workflow script, its config's params."""

    def __init__(self, name: str, root: Path, inputs: dict, args: argparse.Namespace, tmp: Path):
        self.name, self.root, self.src = name, root, root / "src"
        cmd = [sys.executable, __file__, "--config-worker", str(root / args.config)]
        cmd += ["--budget", str(args.budget)]
        params = json.loads(_child(cmd, self.src)[1])
        out = tmp / f"{name}-out"
        out.mkdir()
        self.out = {"table": str(out / "run.tsv"), "log": str(out / "run.mcap")}
        spec = {
            "input": inputs,
            "output": self.out,
            "params": {**params, "seed": args.seed},
            "wildcards": {"strategy": args.strategy, "motivation": args.motivation},
            "log": str(out / "simulate.log"),
            "scriptdir": str(root / "workflow" / "scripts"),
            "script": str(root / SCRIPT),
        }
        self.spec = out / "job.json"
        self.spec.write_text(json.dumps(spec))
        self.kind = "command" if "run_command" in (root / SCRIPT).read_text() else "script"
        request = {
            "strategy": args.strategy,
            "motivation": args.motivation,
            "seed": args.seed,
            **{k: params[k] for k in ("simulation", "learner", "progress", "planner")},
        }
        self.argv = [sys.executable, str(root / SCRIPT), json.dumps(request)]
        self.argv += ["--graph", inputs["graph"], "--frames", *inputs["frames"]]
        self.argv += ["--centroids", *inputs["centroids"], "--samples", *inputs["samples"]]
        self.argv += ["--table", self.out["table"], "--mcap", self.out["log"]]
        self.argv += ["--log", spec["log"]]
        if self.kind == "script":
            self.argv = [sys.executable, __file__, "--job-worker", str(self.spec)]

    def imports(self, code: str | None = None) -> tuple[float, dict]:
        code = IMPORTS[self.kind] if code is None else code
        cpu, out = _child([sys.executable, __file__, "--import-worker", code], self.src)
        return cpu, json.loads(out)

    def job(self) -> float:
        return _child(self.argv, self.src)[0]

    def warm_job(self, sockets: Path) -> float | None:
        """The job as the workflow runs it on this machine (``RLIAC_WARM_WORKER=1``): the
        CPU of the job's process plus that of the warm worker's child (from the job's
        log); None if no worker ran it (the first job starts the server)."""
        env = {"RLIAC_WARM_WORKER": "1", "RLIAC_WARM_WORKER_DIR": str(sockets)}
        cpu = _child(self.argv, self.src, **env)[0]
        text = Path(self.out["log"]).with_name("simulate.log").read_text()
        found = re.search(r"the warm worker's child used ([0-9.]+) s of CPU", text)
        return None if found is None else cpu + float(found.group(1))

    def outputs(self) -> list[bytes]:
        return [Path(p).read_bytes() for p in self.out.values()]


def _tops(names: set[str]) -> list[str]:
    """The names of ``names`` none of whose parent packages is in ``names``."""
    parents = lambda m: {m.rsplit(".", k)[0] for k in range(1, m.count(".") + 1)}  # noqa: E731
    return sorted(m for m in names if not parents(m) & names)


def _median(xs: list[float]) -> float:
    xs = sorted(xs)
    n = len(xs)
    return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--results", help="folder holding <experiment>/ (default: a tiny building)")
    ap.add_argument("--experiment", default="default")
    ap.add_argument("--graph", default="short")
    ap.add_argument("--config", default=DEFAULT_CONFIG, help="each version's own, by default")
    ap.add_argument("--strategy", default="rnd")
    ap.add_argument("--motivation", default="progress")
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--budget", type=float, default=100.0, help="simulated seconds of the run")
    ap.add_argument("--repeats", type=int, default=5, help="measurements per version (median)")
    ap.add_argument("--baseline", default="HEAD", help="git revision")
    ap.add_argument(
        "--worker", action="store_true", help="also this checkout's job by the warm worker"
    )
    ap.add_argument("--config-worker", help=argparse.SUPPRESS)
    ap.add_argument("--import-worker", help=argparse.SUPPRESS)
    ap.add_argument("--job-worker", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.config_worker:
        return _config_worker(args.config_worker, args.budget)
    if args.import_worker:
        return _import_worker(args.import_worker)
    if args.job_worker:
        return _job_worker(args.job_worker)
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        if args.results:
            res = Path(args.results) / args.experiment
            inputs = _experiment_inputs(res, args.graph)
            if not Path(inputs["graph"]).exists() or not inputs["samples"]:
                raise SystemExit(f"{res}: no graph {args.graph!r} or no region tables")
            where = f"{res}, {args.graph} corridor"
        else:
            (tmp / "inputs").mkdir()
            inputs, where = _tiny_inputs(tmp / "inputs"), "a tiny building of 8 regions"
        base_root = tmp / "baseline"
        base_root.mkdir()
        _export(args.baseline, base_root)
        script = subprocess.run(
            ["git", "-C", str(REPO), "show", f"{args.baseline}:{SCRIPT}"],
            check=True,
            capture_output=True,
        ).stdout
        (base_root / SCRIPT).parent.mkdir(parents=True)
        (base_root / SCRIPT).write_bytes(script)
        versions = [
            Version("baseline", base_root, inputs, args, tmp),
            Version("now", REPO, inputs, args, tmp),
        ]
        for v in versions:  # numba's cache of each version's kernels, the page cache
            v.job()
        sockets = tmp / "sockets"
        sockets.mkdir(mode=0o700)
        now = versions[1]
        direct = now.outputs()
        warm: list[float] = []
        if args.worker:
            for _ in range(40):  # the first job starts the server; then it warms up
                if now.warm_job(sockets) is not None:
                    break
                time.sleep(0.25)
            else:
                raise SystemExit(f"no warm worker started (its log: {sockets})")
            warm_same = now.outputs() == direct
        times = {v.name: {"imports": [], "job": []} for v in versions}
        floor: list[float] = []
        modules = {}
        for _ in range(args.repeats):
            for v in versions:
                cpu, info = v.imports()
                times[v.name]["imports"].append(cpu)
                modules[v.name] = set(info["modules"])
                times[v.name]["job"].append(v.job())
            floor.append(versions[1].imports(FLOOR)[0])
            if args.worker:
                cpu = now.warm_job(sockets)
                if cpu is not None:
                    warm.append(cpu)
        same = versions[0].outputs() == versions[1].outputs()
    print(
        f"{where}: {args.strategy} / {args.motivation}, seed {args.seed}, "
        f"{args.budget:g} s simulated; CPU s of a whole process, median of {args.repeats}"
    )
    print("the job: " + ", ".join(f"{v.name} a {v.kind}" for v in versions))
    print(f"{'':<10} {'baseline':>9} {'now':>9} {'now / baseline':>15}")
    for key, label in (("imports", "imports"), ("job", "whole job")):
        b, n = _median(times["baseline"][key]), _median(times["now"][key])
        print(f"{label:<10} {b:9.3f} {n:9.3f} {n / b:15.2f}")
    if args.worker:
        b, n = _median(times["baseline"]["job"]), _median(times["now"]["job"])
        w = _median(warm)
        print(
            f"{'warm job':<10} {'':>9} {w:9.3f} {w / b:15.2f}   "
            f"(now's job by the warm worker: its process + the child; {w / n:.2f} of now's "
            f"whole job; outputs {'identical' if warm_same else 'DIFFER'})"
        )
    print(f"{'floor':<10} {_median(floor):>9.3f}   ({FLOOR})")
    gone = _tops(modules["baseline"] - modules["now"])
    extra = _tops(modules["now"] - modules["baseline"])
    print(
        f"modules imported: baseline {len(modules['baseline'])}, now {len(modules['now'])}; "
        f"no longer: {', '.join(gone) or '-'}; new: {', '.join(extra) or '-'}"
    )
    print("outputs (run table, MCAP log):", "identical" if same else "DIFFER")


if __name__ == "__main__":
    main()
