# Configuration validation, path conventions and input functions shared by every stage.

import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError
from snakemake.settings.types import DeploymentMethod

import rliac.analysis.runs
import rliac.config
import rliac.data.fingerprint
import rliac.data.prepare
import rliac.errors
import rliac.explore.run_command
import rliac.layout as layout
import rliac.scenarios
import rliac.scheduling
import rliac.worker

# one pending re-evaluation timer in Snakemake's scheduler, not one per finished job
# (rliac.scheduling: the main process's own CPU on long sweeps)
rliac.scheduling.keep_one_reevaluation_timer()

# the same validation as `rliac config check` (schema, defaults, consistency), in place
try:
    rliac.config.validate_config(config)
except rliac.errors.ConfigError as exc:
    raise WorkflowError(str(exc)) from None


# the results' folders (rliac.layout, where every path of the workflow is made)
RESULTS = str(layout.experiment_dir(config))
MANIFEST = str(layout.manifest_path(config))
SOURCE = config["dataset"]["source"]
SEQUENCES = rliac.config.sequences(config)  # [(scene, sequence, role)]
SCENE_OF = {seq: scene for scene, seq, _ in SEQUENCES}
SEQUENCE_NAMES = [seq for _, seq, _ in SEQUENCES]
ROLE_OF = {seq: role for _, seq, role in SEQUENCES}
CACHE_FORMAT = config["cache"]["format"]
RUNS = str(layout.runs_dir(config))
ROOM_SEQUENCES = [seq for _, seq, role in SEQUENCES if role == "room"]
CORRIDOR_SEQUENCES = [seq for _, seq, role in SEQUENCES if role == "corridor"]
SIM = config["simulation"]
RUN_COMBOS = rliac.config.sweep_combos(config)
SYN_ROOT = str(layout.synthetic_dataset_root(config))
SYN_GT = str(layout.synthetic_groundtruth_root(config))
# every scenario of scenarios.define (merged and validated above), and those that run
SCENARIOS = rliac.scenarios.load_scenarios(config)
SCENARIOS_RUN = [SCENARIOS[name] for name in rliac.scenarios.selected(config)]
# the base experiment on the scenarios' seeds (scenarios.seeds), which the ablation
# compares them with: a scenario without overrides named "default", when any runs
BASE_AT_SEEDS = rliac.scenarios.base_at_seeds(config) if SCENARIOS_RUN else None
if BASE_AT_SEEDS is not None:
    SCENARIOS[BASE_AT_SEEDS.name] = BASE_AT_SEEDS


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
    files = layout.synthetic_sequence_files(config, scene, sequence)
    return {name: str(path) for name, path in files.items()}


# The real dataset: an extracted copy given by the user (dataset.root), or the
# download, whose job writes a receipt next to its folder (the folder itself is not the
# rule's output, so that Snakemake never deletes a folder the download did not make).
DATASET_ROOT = config["dataset"]["root"]
DOWNLOAD_DIR = config["dataset"]["download_dir"]
DOWNLOAD_RECEIPT = str(layout.download_receipt(config))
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
    names = ["odometry.tsv", "trajectories.png", "segmentation.tsv"]
    targets = [layout.qc_path(config, name) for name in names]
    for seq in SEQUENCE_NAMES:
        targets += [
            layout.cache_path(config, seq),
            layout.sequence_path(config, "region_frames", seq),
            layout.sequence_path(config, "region_centroids", seq),
            layout.sequence_path(config, "masks_figure", seq),
        ]
    return [str(path) for path in targets]


def run_seed(wildcards):
    """The seed of one run (rliac.config.run_seed, as `rliac simulate --seed K`)."""
    return rliac.config.run_seed(config, int(wildcards.seed))


# The exploration jobs' shell command, `$RLIAC_JOB_PYTHON $RLIAC_SIMULATE_COMMAND ...`
# (workflow/scripts/simulate.py): environment variables, not params, so that a checkout or
# an interpreter in another folder reruns no run. Its Python is the one Snakemake would
# choose for a script: the environment's with --sdm conda or apptainer, else Snakemake's
# own. Jobs on a cluster's nodes parse this file again and set them there.
rliac.explore.run_command.set_command_environment(
    (
        "python"
        if {DeploymentMethod.CONDA, DeploymentMethod.APPTAINER}
        & set(workflow.deployment_settings.deployment_method)
        else sys.executable
    ),
    Path(workflow.basedir) / "workflow" / "scripts" / "simulate.py",
)


def simulate_request(wildcards):
    """One exploration job's request, the JSON argument of its command
    (rliac.explore.run_command), from the wildcards alone (Snakemake compares only such
    params to rerun a run whose parameters changed): strategy, motivation and seed, and
    the sections of the configuration a run reads (the sweep's own keys, seeds,
    graphs..., change no run); for a scenario, its merged configuration and the
    conditional keys whose base run it copies when they decided nothing."""
    scenario = getattr(wildcards, "scenario", None)
    if scenario is None:
        section = lambda name: config[name]  # noqa: E731
        seed = run_seed(wildcards)
        conditional, base = [], {}
    else:
        section = lambda name: scenario_section(wildcards, name)  # noqa: E731
        seed = rliac.config.run_seed(SCENARIOS[scenario].config, int(wildcards.seed))
        conditional = SCENARIOS[scenario].conditional_keys(
            wildcards.strategy, wildcards.motivation
        )
        base = scenario_base_run(wildcards)
    params = dict(
        strategy=wildcards.strategy,
        motivation=wildcards.motivation,
        seed=int(seed),
        simulation=rliac.config.run_section(section("simulation")),
        learner=section("learner"),
        progress=section("progress"),
        planner=section("planner"),
    )
    return rliac.explore.run_command.request_json(
        params, conditional, base.get("base_table"), base.get("base_log")
    )


def run_targets():
    """Every run table of the sweep (rliac.analysis.runs.sweep_runs)."""
    return [
        rliac.analysis.runs.run_path(RUNS, key)
        for key in rliac.analysis.runs.sweep_runs(SIM)
    ]


def claims_run_targets():
    """Every run table the claims read: the sweep's, and the further seeds of the claim
    rows graded on seeds of their own (results.claim_seeds;
    rliac.analysis.runs.claim_runs)."""
    return run_targets() + [
        rliac.analysis.runs.run_path(RUNS, key)
        for key in rliac.analysis.runs.claim_runs(config)
    ]


# the runs each figure reads, chosen by the package (rliac.analysis.runs.figure_runs)
FIGURE_RUNS = {
    fig: [
        rliac.analysis.runs.run_path(RUNS, key)
        for key in rliac.analysis.runs.figure_runs(fig, SIM, config["results"])
    ]
    for fig in layout.FIGURE_STEMS
}
FIGURE_NAMES = layout.FIGURE_STEMS


def results_targets():
    """Every figure and table of the results stage."""
    out = [
        layout.table_path(config, "claims.tsv"),
        layout.table_path(config, "summary.tsv"),
        layout.config_path(config),
    ]
    for name in FIGURE_NAMES.values():
        out += [
            layout.figure_path(config, name + suffix) for suffix in (".png", ".pdf")
        ]
    return [str(path) for path in out]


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


def scenario_grid(wildcards):
    """The learning grid of the scenario of ``wildcards``; refuses a scenario that learns
    on the base experiment's samples (its grid is the experiment's)."""
    scenario = SCENARIOS[wildcards.scenario]
    if not scenario.own_samples(config):
        raise WorkflowError(
            f"scenario {scenario.name} learns on the base experiment's samples (its "
            f"simulation.grid is the experiment's, {SIM['grid']}): "
            f"{layout.sequence_path(config, 'samples', wildcards.sequence)}"
        )
    return int(scenario.config["simulation"]["grid"])


def scenario_samples_inputs(wildcards):
    """The learning samples a scenario's runs read: its own when it sets another
    simulation.grid (rule scenario_samples), else the base experiment's."""
    scenario = SCENARIOS[wildcards.scenario]
    if scenario.own_samples(config):
        return [
            str(layout.scenario_samples_path(config, scenario.name, s))
            for s in SEQUENCE_NAMES
        ]
    return [str(p) for p in layout.sequence_paths(config, "samples", SEQUENCE_NAMES)]


def scenario_base_run(wildcards):
    """The base run that a scenario's run is a copy of if the scenario's keys decided
    nothing in it (rliac.scenarios.CONDITIONAL): its table and log; nothing when the run
    is simulated in any case."""
    keys = SCENARIOS[wildcards.scenario].conditional_keys(
        wildcards.strategy, wildcards.motivation
    )
    if not keys:
        return {}
    run = (wildcards.graph, wildcards.strategy, wildcards.motivation, wildcards.seed)
    runs = layout.runs_dir(config)
    return {
        "base_table": str(layout.run_path(runs, *run)),
        "base_log": str(layout.run_path(runs, *run, ".mcap")),
    }


def scenario_run_inputs(wildcards):
    """Every run table the claims of a scenario read: its own, the base sweep's."""
    runs = rliac.scenarios.scenario_runs(SCENARIOS[wildcards.scenario], RESULTS)
    return [path for path, _ in runs]


def ablation_inputs():
    """The claims tables of the ablation: the base experiment's, then each scenario's."""
    return [rliac.scenarios.ablation_base_table(config, RESULTS)] + [
        rliac.scenarios.claims_table(RESULTS, s.name) for s in SCENARIOS_RUN
    ]


def travel_sweep_scenarios():
    """The scenarios of scenarios.run that set only simulation.travel_scale: the
    travel-cost sweep (rliac.analysis.travel_sweep), beside the base experiment."""
    return [s for s in SCENARIOS_RUN if list(s.keys) == ["simulation.travel_scale"]]


def travel_sweep_runs():
    """Every run table the travel-cost sweep reads -> its travel scale: RL-IAC (both),
    RND, IAC and RND+learn driven by progress, on every graph, on the sweep scenarios'
    seeds; the base experiment's at its own scale."""
    from rliac.analysis.travel_sweep import OTHERS, RLIAC_ARMS

    sweep = travel_sweep_scenarios()
    if not sweep:
        return {}
    strategies = [s for s in RLIAC_ARMS + OTHERS if s in SIM["strategies"]]
    out = {}
    sim = sweep[0].config["simulation"]
    seeds = range(sim["first_seed"], sim["first_seed"] + sim["seeds"])
    for g in SIM["graphs"]:
        for strategy in strategies:
            for k in seeds:
                path = rliac.scenarios.run_table(RESULTS, g, strategy, "progress", k)
                out[path] = SIM["travel_scale"]
    for s in sweep:
        for path, rerun in rliac.scenarios.scenario_runs(s, RESULTS):
            parts = path.split("/")
            if rerun and parts[-3] in strategies and parts[-2] == "progress":
                out[path] = s.config["simulation"]["travel_scale"]
    return out


def scenario_targets():
    """What the scenarios of scenarios.run make (nothing when none runs): their claims
    tables (and so their runs), the ablation table and figure, and the travel-cost
    sweep's tables and figure when its scenarios run."""
    if not SCENARIOS_RUN:
        return []
    out = ablation_inputs()[1:]
    out += [
        str(layout.table_path(config, "ablation.tsv")),
        str(layout.figure_path(config, "ablation.png")),
        str(layout.figure_path(config, "ablation.pdf")),
    ]
    if travel_sweep_scenarios():
        out += [
            str(layout.table_path(config, "travel_sweep.tsv")),
            str(layout.table_path(config, "travel_sweep_claims.tsv")),
            str(layout.figure_path(config, "travel_sweep.png")),
        ]
    return out
