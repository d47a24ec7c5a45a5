"""One results layout: rliac.layout's paths are those the rules, the analysis and the
scenarios use."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import rliac.analysis.runs as analysis_runs
import rliac.layout as layout
import rliac.scenarios
from rliac.formats.frames import frame_paths, labels_path
from rliac.formats.groundtruth import info_path, mask_path, poses_path

REPO = Path(__file__).resolve().parents[1]
CONFIG = {
    "experiment": "exp",
    "cache": {"format": "npz"},
    "dataset": {"download_dir": "resources/rgbd-scenes-v1", "root": None},
}


def test_every_path_is_under_the_experiment():
    exp = layout.experiment_dir(CONFIG)
    assert exp == Path("results/exp")
    per_sequence = [layout.sequence_path(CONFIG, kind, "s_1") for kind in layout.SEQUENCE_FILES]
    per_sequence.append(layout.cache_path(CONFIG, "s_1"))
    paths = per_sequence + [
        layout.manifest_path(CONFIG),
        layout.graph_path(CONFIG, "short"),
        layout.region_map_path(CONFIG, "short"),
        layout.navigation_graph_figure(CONFIG, "short", ".pdf"),
        layout.run_path(layout.runs_dir(CONFIG), "short", "rnd", "progress", 0),
        layout.table_path(CONFIG, "claims.tsv"),
        layout.table_path(CONFIG, "claims.tsv", "sc"),
        layout.figure_path(CONFIG, "fig7_error_vs_time.png"),
        layout.qc_path(CONFIG, "odometry.tsv"),
        layout.config_path(CONFIG),
        layout.log_path(CONFIG, "simulate", "short/rnd/progress/seed0"),
        layout.benchmark_path(CONFIG, "odometry/s_1"),
    ]
    assert all(p.is_relative_to(exp) for p in paths)
    assert len(set(paths)) == len(paths)  # no two things in one file
    # one file per sequence, told apart by the sequence's name
    again = [layout.sequence_path(CONFIG, kind, "t_2") for kind in layout.SEQUENCE_FILES]
    again.append(layout.cache_path(CONFIG, "t_2"))
    assert [str(p).replace("s_1", "t_2") for p in per_sequence] == [str(p) for p in again]
    assert layout.sequence_paths(CONFIG, "samples", ["a_1", "b_1"]) == [
        layout.sequence_path(CONFIG, "samples", s) for s in ("a_1", "b_1")
    ]
    with pytest.raises(ValueError, match="known: trajectory"):
        layout.sequence_path(CONFIG, "trajectories", "s_1")


def test_cache_suffix_follows_the_format():
    assert layout.cache_path(CONFIG, "s_1").suffix == ".npz"
    assert layout.cache_path({**CONFIG, "cache": {"format": "mcap"}}, "s_1").suffix == ".mcap"


def test_wildcards_pass_through():
    """The rules give wildcards for the names they leave open; they come out whole."""
    seg = layout.sequence_path(CONFIG, "segmentation", "{sequence}")
    assert str(seg) == "results/exp/perception/segmentation/{sequence}.npz"
    run = layout.run_path(layout.runs_dir(CONFIG, "{scenario}"), "{g}", "{s}", "{m}", "{k}")
    assert str(run) == "results/exp/scenarios/{scenario}/runs/{g}/{s}/{m}/seed{k}.tsv"


def test_synthetic_files_are_the_dataset_formats_paths():
    root, gt = layout.synthetic_dataset_root(CONFIG), layout.synthetic_groundtruth_root(CONFIG)
    files = layout.synthetic_sequence_files(CONFIG, "room1", "room1_1")
    assert files["frames"] == frame_paths(root, "room1", "room1_1", 1)[0].parent
    assert files["labels"] == labels_path(root, "room1", "room1_1")
    assert files["masks"] == mask_path(gt, "room1", "room1_1", 1).parent
    assert files["poses"] == poses_path(gt, "room1", "room1_1")
    assert files["info"] == info_path(gt, "room1", "room1_1")
    assert "labels" not in layout.synthetic_sequence_files(CONFIG, "background", "background_1")


def test_download_receipt_is_beside_its_folder():
    assert layout.download_receipt(CONFIG) == Path("resources/rgbd-scenes-v1.download.json")


@pytest.mark.parametrize("scenario", [None, "fewer_trees"])
def test_run_paths_agree_with_the_analysis_and_the_scenarios(scenario):
    runs = layout.runs_dir(CONFIG, scenario)
    key = analysis_runs.RunKey("long", "rliac_backward", "novelty", 7)
    path = layout.run_path(runs, *key.__dict__.values())
    assert analysis_runs.parse_run_path(path) == key
    assert analysis_runs.run_path(runs, key) == str(path)
    root = str(layout.experiment_dir(CONFIG))
    if scenario is not None:
        root = str(layout.scenario_dir(CONFIG, scenario))
    assert rliac.scenarios.run_table(root, *key.__dict__.values()) == str(path)
    assert layout.run_path(runs, "g", "s", "m", 0, ".mcap").suffix == ".mcap"


def test_claims_tables_agree_with_the_scenarios():
    exp = str(layout.experiment_dir(CONFIG))
    base = rliac.scenarios.claims_table(exp, rliac.scenarios.BASE)
    assert base == str(layout.table_path(CONFIG, "claims.tsv"))
    assert rliac.scenarios.claims_table(exp, "sc") == str(
        layout.table_path(CONFIG, "claims.tsv", "sc")
    )
    assert rliac.scenarios.scenario_dir(exp, "sc") == str(layout.scenario_dir(CONFIG, "sc"))


# results/<experiment> folders that a rule must not compose itself
_PATH_FSTRING = re.compile(
    r'f"\{(RESULTS|LOGS|BENCH|PERC|CACHE|QC|RUNS|FIGURES|TABLES|SYN_ROOT|SYN_GT)\}'
)


def _workflow_files() -> list[Path]:
    """The Snakefile and every rule file it includes."""
    rules = sorted((REPO / "workflow" / "rules").glob("*.smk"))
    assert rules, "no rule files found"
    return [REPO / "Snakefile", *rules]


def _composed_paths(path: Path) -> list[str]:
    return [
        f"{path.name}:{n}: {line.strip()}"
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if _PATH_FSTRING.search(line)
    ]


def test_the_rules_take_their_paths_from_the_layout():
    found = [hit for path in _workflow_files() for hit in _composed_paths(path)]
    assert not found, "paths composed in the rules, not by rliac.layout:\n" + "\n".join(found)


def test_the_scan_finds_a_composed_path(tmp_path):
    """The check above would see the kind of path it forbids, in the Snakefile too."""
    snakefile = tmp_path / "Snakefile"
    snakefile.write_text('rule all:\n    input:\n        f"{QC}/warnings.tsv",\n')
    assert _composed_paths(snakefile) == ['Snakefile:3: f"{QC}/warnings.tsv",']
    assert REPO / "Snakefile" in _workflow_files()
