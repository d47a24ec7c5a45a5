# Configuration validation, path conventions and input functions shared by every stage.

from pathlib import Path

import jsonschema

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

import rliac.config
import rliac.data.fingerprint
import rliac.data.prepare
import rliac.errors
import rliac.layout as layout
import rliac.scenarios

try:
    validate(config, "../schemas/config.schema.yaml", set_default=True)
except WorkflowError as exc:
    cause = exc.__cause__ or exc.__context__
    if not isinstance(cause, jsonschema.ValidationError):
        raise
    raise WorkflowError(rliac.config.describe_validation_error(cause)) from None

try:
    rliac.config.check_consistency(config)
except rliac.errors.ConfigError as exc:
    raise WorkflowError(str(exc)) from None


EXP = config["experiment"]
RESULTS = f"results/{EXP}"
LOGS = f"{RESULTS}/logs"
BENCH = f"{RESULTS}/benchmarks"
MANIFEST = str(layout.manifest_path(config))
SOURCE = config["dataset"]["source"]
SEQUENCES = rliac.config.sequences(config)  # [(scene, sequence, role)]
SCENE_OF = {seq: scene for scene, seq, _ in SEQUENCES}
SEQUENCE_NAMES = [seq for _, seq, _ in SEQUENCES]
ROLE_OF = {seq: role for _, seq, role in SEQUENCES}
PERC = f"{RESULTS}/perception"
CACHE = f"{RESULTS}/cache"
QC = f"{RESULTS}/qc"
CACHE_FORMAT = config["cache"]["format"]
RUNS = f"{RESULTS}/runs"
FIGURES = f"{RESULTS}/figures"
ROOM_SEQUENCES = [seq for _, seq, role in SEQUENCES if role == "room"]
CORRIDOR_SEQUENCES = [seq for _, seq, role in SEQUENCES if role == "corridor"]
SIM = config["simulation"]
RUN_COMBOS = rliac.config.sweep_combos(config)
SYN_ROOT = str(layout.synthetic_dataset_root(config))
SYN_GT = str(layout.synthetic_groundtruth_root(config))
# every scenario of scenarios.define (merged and validated above), and those that run
SCENARIOS = rliac.scenarios.load_scenarios(config)
SCENARIOS_RUN = [SCENARIOS[name] for name in rliac.scenarios.selected(config)]


wildcard_constraints:
    scene=r"[A-Za-z0-9_]+",
    sequence="|".join(SEQUENCE_NAMES) if SEQUENCE_NAMES else r"[A-Za-z0-9_]+_[0-9]+",
    graph="short|long",
    strategy=r"[a-z][a-z0-9_]*",
    motivation=r"[a-z][a-z0-9_]*",
    seed=r"[0-9]+",
    # a defined scenario's name (a pattern that matches nothing when none is defined)
    scenario="|".join(SCENARIOS) if SCENARIOS else r"(?!x)x",


def synthetic_sequence_outputs(scene, sequence):
    """Files and folders that make up one rendered synthetic sequence (corridor
    sequences have no .mat labels, like the dataset's `background` scene)."""
    out = {
        "frames": f"{SYN_ROOT}/{scene}/{sequence}",
        "masks": f"{SYN_GT}/{scene}/{sequence}",
        "poses": f"{SYN_GT}/{scene}/{sequence}_poses.txt",
        "info": f"{SYN_GT}/{scene}/{sequence}_info.json",
    }
    if scene != "background":
        out["labels"] = f"{SYN_ROOT}/{scene}/{sequence}.mat"
    return out


# The real dataset: an extracted copy given by the user (dataset.root), or the
# download, whose job writes a receipt next to its folder (the folder itself is not the
# rule's output, so that Snakemake never deletes a folder the download did not make).
DATASET_ROOT = config["dataset"]["root"]
DOWNLOAD_DIR = config["dataset"]["download_dir"]
DOWNLOAD_RECEIPT = f"{Path(DOWNLOAD_DIR)}.download.json"
if SOURCE != "synthetic" and DATASET_ROOT and not Path(DATASET_ROOT).is_dir():
    raise WorkflowError(
        f"config: 'dataset.root' is {DATASET_ROOT!r}, which is not a folder (a relative "
        f"path is taken from the working directory, {Path.cwd()}); set it to the folder "
        "that holds the extracted RGB-D Scenes v1 scene folders"
    )
# Room sequences without usable labels stop the run before any job (a download is
# checked once it is there).
try:
    rliac.data.prepare.check_labels(config)
except rliac.errors.RliacError as exc:
    raise WorkflowError(str(exc)) from None


def dataset_inputs(wildcards=None):
    """What the dataset manifest depends on: rendered sequences, the frame folders and
    label files of the configured sequences of a given extracted copy, or the download's
    receipt."""
    if SOURCE == "synthetic":
        out = []
        for scene, seq, _ in SEQUENCES:
            out += list(synthetic_sequence_outputs(scene, seq).values())
        return out
    if DATASET_ROOT:
        paths = rliac.data.fingerprint.sequence_paths(DATASET_ROOT, SEQUENCES)
        return [str(p) for p in paths]
    return [DOWNLOAD_RECEIPT]


def manifest_params():
    """Everything the manifest job reads besides its inputs: the source, the dataset's
    folder, the sequences, the camera, and (for a given extracted copy) a fingerprint of
    the sequences' files, so that a change to any of them reruns the manifest and
    everything after it."""
    if SOURCE == "synthetic":
        root, gt_root, files = SYN_ROOT, SYN_GT, None
    elif DATASET_ROOT:
        root, gt_root = DATASET_ROOT, None
        files = rliac.data.fingerprint.fingerprint(DATASET_ROOT, SEQUENCES)
    else:
        root, gt_root, files = DOWNLOAD_DIR, None, None
    return {
        "source": SOURCE,
        "root": str(root),
        "groundtruth_root": gt_root,
        "sequences": [list(s) for s in SEQUENCES],
        "camera": rliac.config.intrinsics(config).to_dict(),
        "files": files,
        "groundtruth_source": config["groundtruth"]["source"],
    }


MANIFEST_PARAMS = manifest_params()


def sequence_inputs(wildcards):
    """Inputs of a per-sequence job: the manifest and, for the synthetic building, the
    sequence's own rendered files (so that rerendering one sequence reruns only its
    jobs)."""
    out = {"manifest": MANIFEST}
    if SOURCE == "synthetic":
        scene = SCENE_OF[wildcards.sequence]
        files = synthetic_sequence_outputs(scene, wildcards.sequence)
        out["frames"] = files["frames"]
        out["masks"] = files["masks"]
    return out


def perception_targets():
    """Everything the perception stage makes for every sequence of the experiment."""
    targets = [f"{QC}/odometry.tsv", f"{QC}/trajectories.png", f"{QC}/segmentation.tsv"]
    for seq in SEQUENCE_NAMES:
        targets += [
            f"{CACHE}/{seq}.{CACHE_FORMAT}",
            f"{PERC}/regions/{seq}_regions.tsv",
            f"{PERC}/regions/{seq}_centroids.tsv",
            f"{QC}/masks/{seq}.png",
        ]
    return targets


def run_seed(wildcards):
    """The seed of one run: the experiment's seed and the run's number together."""
    return int(config["seed"]) * 100003 + int(wildcards.seed)


def run_targets():
    """Every run table of the sweep."""
    return [
        f"{RUNS}/{g}/{s}/{m}/seed{k}.tsv"
        for g in SIM["graphs"]
        for s, m in RUN_COMBOS
        for k in range(SIM["seeds"])
    ]


def runs_of(strategies=None, motivations=None):
    """Run tables of the sweep, optionally only some strategies / motivations."""
    return [
        f"{RUNS}/{g}/{s}/{m}/seed{k}.tsv"
        for g in SIM["graphs"]
        for s, m in RUN_COMBOS
        if (strategies is None or s in strategies)
        and (motivations is None or m in motivations)
        for k in range(SIM["seeds"])
    ]


FIG6 = config["results"]["fig6"]
FIGURE_RUNS = {
    "fig6": [
        f"{RUNS}/{FIG6['graph']}/{FIG6['strategy']}/{FIG6['motivation']}/seed{k}.tsv"
        for k in range(SIM["seeds"])
    ],
    "fig7": runs_of(motivations=["progress"]),
    "fig8": runs_of(motivations=["progress"]),
    "fig9": runs_of(strategies=[SIM["motivation_strategy"]]),
}
FIGURE_NAMES = layout.FIGURE_STEMS
TABLES = f"{RESULTS}/tables"


def results_targets():
    """Every figure and table of the results stage."""
    out = [f"{TABLES}/claims.tsv", f"{TABLES}/summary.tsv", f"{RESULTS}/config.yaml"]
    for name in FIGURE_NAMES.values():
        out += [f"{FIGURES}/{name}.png", f"{FIGURES}/{name}.pdf"]
    return out


# Scenarios (rliac.scenarios; rules in scenarios.smk): a scenario reruns under
# results/<experiment>/scenarios/<name>/ the runs its overrides affect, and reads the
# others from the base sweep.
def scenario_section(wildcards, section):
    """A section of the merged configuration of the scenario of ``wildcards``; refuses a
    run that the scenario does not rerun (it is the base sweep's)."""
    scenario = SCENARIOS[wildcards.scenario]
    if hasattr(wildcards, "strategy") and not scenario.reruns_run(
        wildcards.strategy, wildcards.motivation
    ):
        base = rliac.scenarios.run_table(
            RESULTS,
            wildcards.graph,
            wildcards.strategy,
            wildcards.motivation,
            wildcards.seed,
        )
        raise WorkflowError(
            f"scenario {scenario.name} does not change the runs of {wildcards.strategy} with "
            f"{wildcards.motivation} (its overrides: {scenario.changes()}); it reads the "
            f"base run {base} (set 'scenarios.define.{scenario.name}.reruns: all' to rerun "
            "every run)"
        )
    return scenario.config[section]


def scenario_run_inputs(wildcards):
    """Every run table the claims of a scenario read: its own, the base sweep's."""
    runs = rliac.scenarios.scenario_runs(SCENARIOS[wildcards.scenario], RESULTS)
    return [path for path, _ in runs]


def ablation_inputs():
    """The claims tables of the ablation: the base experiment's, then each scenario's."""
    names = [rliac.scenarios.BASE] + [s.name for s in SCENARIOS_RUN]
    return [rliac.scenarios.claims_table(RESULTS, name) for name in names]


def scenario_targets():
    """What the scenarios of scenarios.run make (nothing when none runs): their claims
    tables (and so their runs), and the ablation table and figure."""
    if not SCENARIOS_RUN:
        return []
    out = ablation_inputs()[1:]
    out += [
        f"{TABLES}/ablation.tsv",
        f"{FIGURES}/ablation.png",
        f"{FIGURES}/ablation.pdf",
    ]
    return out
