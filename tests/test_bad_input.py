"""Bad input, hostile archives and damaged run tables, end to end: each case runs the
command a user would (``rliac ...`` or ``snakemake ...``), and checks a non-zero exit,
a message naming the cause, and that nothing is left half-written."""

from __future__ import annotations

import errno
import io
import os
import tarfile
from pathlib import Path

import pytest
import yaml

from rliac.cli import main

from .conftest import run_snakemake
from .fake_runs import write_fake_sweep
from .test_download import _cve_2025_4517_tar, dataset_files, make_tar

# --------------------------------------------------------------------------- downloads


def _download(archive: Path, out: Path, cache: Path) -> list[str]:
    return [
        "download",
        "--url",
        archive.as_uri(),
        "--out",
        str(out),
        "--cache-dir",
        str(cache),
        "--timeout",
        "5",
    ]


def test_rliac_download_never_deletes_a_folder_it_did_not_make(tmp_path, capsys):
    archive = tmp_path / "rgbd-scenes.tar"
    archive.write_bytes(make_tar(dataset_files(), mode="w"))
    out = tmp_path / "Documents"
    out.mkdir()
    (out / "notes.txt").write_text("precious")
    assert main(_download(archive, out, tmp_path / "cache")) == 2
    err = capsys.readouterr().err
    assert str(out) in err and "notes.txt" in err and "not empty" in err
    assert sorted(os.listdir(out)) == ["notes.txt"]
    assert (out / "notes.txt").read_text() == "precious"
    assert not (tmp_path / "cache").exists()

    # an empty folder, and then its own earlier extraction, are fine
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(_download(archive, empty, tmp_path / "cache")) == 0
    assert main(_download(archive, empty, tmp_path / "cache")) == 0
    assert (empty / "rgbd-scenes" / "desk" / "desk_1").is_dir()


def test_rliac_download_of_the_cve_2025_4517_archive_writes_nothing_outside(tmp_path, capsys):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    work = tmp_path / "a" / "b" / "c"
    work.mkdir(parents=True)
    archive = tmp_path / "cve.tar"
    archive.write_bytes(_cve_2025_4517_tar(victim))
    before = sorted(str(p) for p in tmp_path.rglob("*"))
    assert main(_download(archive, work / "ds", work / "cache")) == 2
    err = capsys.readouterr().err
    assert "symbolic link" in err and "Nothing was extracted" in err
    assert victim.read_text() == "precious"
    after = sorted(str(p) for p in tmp_path.rglob("*") if "cache" not in p.parts)
    assert after == before


def test_rliac_download_of_an_archive_cut_between_members(tmp_path, capsys):
    data = make_tar(dataset_files(), mode="w")
    with tarfile.open(fileobj=io.BytesIO(data)) as tf:
        last = tf.getmembers()[-1]
    archive = tmp_path / "rgbd-scenes.tar"
    archive.write_bytes(data[: last.offset])  # the labels file is missing
    assert main(_download(archive, tmp_path / "ds", tmp_path / "cache")) == 2
    err = capsys.readouterr().err
    assert "not a complete archive" in err and "cut short" in err
    assert not (tmp_path / "ds").exists()
    assert not (tmp_path / "cache" / "rgbd-scenes.tar").exists()


@pytest.mark.slow
def test_workflow_download_refuses_a_foreign_download_dir(tmp_path):
    archive = tmp_path / "rgbd-scenes.tar"
    archive.write_bytes(make_tar(dataset_files("desk") | dataset_files("background"), "w"))
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("precious")
    cfg = {
        "experiment": "dl",
        "dataset": {
            "source": "rgbd-scenes",
            "download_dir": str(foreign),
            "cache_dir": str(tmp_path / "cache"),
            "archives": [{"url": archive.as_uri()}],
            "room_sequences": ["desk_1"],
            "corridor_sequences": ["background_1"],
        },
    }
    path = tmp_path / "dl.yaml"
    path.write_text(yaml.safe_dump(cfg))
    proc = run_snakemake(
        tmp_path, f"{foreign}.download.json", "--cores", "1", "--configfile", str(path)
    )
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "thesis.tex" in out and "not empty" in out
    assert sorted(os.listdir(foreign)) == ["thesis.tex"]
    assert not Path(f"{foreign}.download.json").exists()


# --------------------------------------------------------------------------- configuration


def _real_cfg(tmp_path: Path, **dataset) -> dict:
    return {
        "experiment": "bad",
        "dataset": {
            "source": "rgbd-scenes",
            "root": str(tmp_path),
            "room_sequences": ["desk_1"],
            "corridor_sequences": ["background_1"],
            **dataset,
        },
    }


@pytest.mark.slow
@pytest.mark.parametrize(
    ("case", "key", "words"),
    [
        ("epsilon nan", "simulation.epsilon", "not a finite number"),
        ("budget inf", "simulation.time_budget_s", "not a finite number"),
        ("experiment newline", "experiment", "control character"),
        ("unknown strategy", "simulation.strategies[1]", "unknown strategy 'rndd'"),
        ("unknown motivation", "simulation.motivations[1]", "unknown motivation 'fun'"),
        ("motivation strategy path", "simulation.motivation_strategy", "not a valid strategy"),
        ("no corridor", "dataset.corridor_sequences", "corridor"),
        ("no synthetic corridor", "synthetic.corridor_sequences", "needs a corridor"),
        ("missing root", "dataset.root", "not a folder"),
        ("rooms float", "synthetic.rooms", "3.0 is not of type 'integer'"),
        ("corridors float", "synthetic.corridor_sequences", "1.0 is not of type 'integer'"),
        ("grid float", "simulation.grid", "12.0 is not of type 'integer'"),
        ("experiment too long", "experiment", "300 characters, more than the 100"),
    ],
)
def test_bad_config_stops_snakemake_before_any_job(case, key, words, tmp_path):
    cfgs = {
        "epsilon nan": "experiment: bad\nsimulation:\n  epsilon: .nan\n",
        "budget inf": "experiment: bad\nsimulation:\n  time_budget_s: .inf\n",
        "experiment newline": 'experiment: "ci\\n"\n',
        "unknown strategy": "experiment: bad\nsimulation:\n  strategies: [rnd_learn, rndd]\n",
        "unknown motivation": "experiment: bad\nsimulation:\n  motivations: [progress, fun]\n",
        "motivation strategy path": (
            "experiment: bad\nsimulation:\n  motivation_strategy: ../../x\n"
        ),
        "no corridor": yaml.safe_dump(_real_cfg(tmp_path, corridor_sequences=None)),
        "no synthetic corridor": "experiment: bad\nsynthetic:\n  corridor_sequences: 0\n",
        "missing root": yaml.safe_dump(_real_cfg(tmp_path, root=str(tmp_path / "nowhere"))),
        "rooms float": "experiment: bad\nsynthetic:\n  rooms: 3.0\n",
        "corridors float": "experiment: bad\nsynthetic:\n  corridor_sequences: 1.0\n",
        "grid float": "experiment: bad\nsimulation:\n  grid: 12.0\n",
        "experiment too long": f"experiment: {'e' * 300}\n",
    }
    path = tmp_path / "bad.yaml"
    path.write_text(cfgs[case])
    proc = run_snakemake(tmp_path, "--cores", "1", "--configfile", str(path))
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert f"'{key}'" in out and words in out, out[-2000:]
    assert "Traceback" not in out
    assert not (tmp_path / "results").exists()


# --------------------------------------------------------------------------- run tables


@pytest.fixture
def sweep(tmp_path) -> list[Path]:
    """Two fake runs of each of two strategies, 60 simulated seconds, and their
    configuration in ``tmp_path / "runs.yaml"``."""
    combos = {("short", "rnd_learn", "progress"): {}, ("short", "iac", "progress"): {}}
    cfg = {"experiment": "runs", "simulation": {"time_budget_s": 60.0, "graphs": ["short"]}}
    (tmp_path / "runs.yaml").write_text(yaml.safe_dump(cfg))
    return write_fake_sweep(tmp_path, combos, seeds=2, horizon_s=60.0)


def _results(tmp_path: Path, what: str) -> list[str]:
    runs, cfg = str(tmp_path / "runs"), str(tmp_path / "runs.yaml")
    return ["results", what, "--runs", runs, "--config", cfg, "--out", str(tmp_path / "out")]


def _edit_cell(path: Path, line: int, column: str, value: str) -> int:
    """Set the cell of ``column`` on line ``line`` (1 = header); return its column number."""
    lines = path.read_text().split("\n")
    header = lines[0].split("\t")
    j = header.index(column)
    cells = lines[line - 1].split("\t")
    cells[j] = value
    lines[line - 1] = "\t".join(cells)
    path.write_text("\n".join(lines))
    return j + 1


@pytest.mark.parametrize(
    ("column", "value", "words"),
    [
        ("time_s", "12,5", "is not a number"),
        ("error", "nan", "'nan' is empty or nan"),
        ("error", "", "'' is empty or nan"),
        ("error", "1.5", "outside [0, 1]"),
        ("error_room2_1", "-0.1", "outside [0, 1]"),
        ("frames", "2.5", "not a whole number"),
        ("action", "jump", "not one of"),
    ],
)
@pytest.mark.parametrize("what", ["summary", "claims"])
def test_bad_run_table_cell_is_named_by_file_line_and_column(
    what, column, value, words, sweep, tmp_path, capsys
):
    bad = sweep[1]
    col = _edit_cell(bad, 5, column, value)
    out = tmp_path / "out"
    assert main(_results(tmp_path, what)) == 2
    err = capsys.readouterr().err
    assert f"{bad}:5:{col}: column '{column}'" in err and words in err
    assert "Traceback" not in err
    assert not out.exists() or os.listdir(out) == []


def test_repeated_header_line_is_named(sweep, tmp_path, capsys):
    bad = sweep[0]
    lines = bad.read_text().split("\n")
    lines.insert(7, lines[0])
    bad.write_text("\n".join(lines))
    out = tmp_path / "out"
    assert main(_results(tmp_path, "summary")) == 2
    err = capsys.readouterr().err
    assert f"{bad}:8: a repeated header line" in err
    assert not out.exists() or os.listdir(out) == []


@pytest.mark.parametrize("what", ["summary", "claims"])
def test_good_run_tables_pass(what, sweep, tmp_path):
    assert main(_results(tmp_path, what)) == 0
    assert (tmp_path / "out" / f"{what}.tsv").is_file()


# --------------------------------------------------------------------------- the file system


@pytest.fixture
def read_only(tmp_path, monkeypatch) -> Path:
    """A folder in which nothing can be created: made read-only, or, for root (whom
    permissions do not stop), one whose temporary files fail as on a read-only mount."""
    folder = tmp_path / "ro"
    folder.mkdir()
    if os.geteuid() != 0:
        folder.chmod(0o555)
        yield folder
        folder.chmod(0o755)
        return
    import tempfile

    def refused(real):
        def make(*args, dir=None, **kwargs):  # noqa: A002
            if dir is not None and Path(dir).resolve().is_relative_to(folder):
                raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(Path(dir) / ".x.tmp"))
            return real(*args, dir=dir, **kwargs)

        return make

    monkeypatch.setattr(tempfile, "mkstemp", refused(tempfile.mkstemp))
    monkeypatch.setattr(tempfile, "mkdtemp", refused(tempfile.mkdtemp))
    yield folder


def _one_line_naming(err: str, path: Path, *causes: str) -> None:
    lines = [line for line in err.splitlines() if line.startswith("rliac: error:")]
    assert len(lines) == 1, err
    assert str(path) in lines[0] and any(c in lines[0] for c in causes), err
    assert ".tmp" not in lines[0] and "Traceback" not in err


_READ_ONLY = ("Read-only file system", "Permission denied")


@pytest.mark.parametrize("where", ["read-only", "not a folder", "name too long"])
def test_results_summary_names_an_output_it_cannot_write(where, sweep, read_only, tmp_path, capsys):
    if where == "read-only":
        out, causes = read_only / "out", _READ_ONLY
    elif where == "not a folder":
        (tmp_path / "file").write_text("")
        out, causes = tmp_path / "file" / "out", ("Not a directory", "File exists")
    else:
        out, causes = tmp_path / ("x" * 300), ("File name too long",)
    args = _results(tmp_path, "summary")
    args[-1] = str(out)
    assert main(args) == 2
    _one_line_naming(capsys.readouterr().err, out, *causes)
    assert not (read_only / "out" / "summary.tsv").exists()


@pytest.mark.parametrize("where", ["read-only", "not a folder", "name too long"])
def test_rliac_download_names_an_output_it_cannot_write(where, read_only, tmp_path, capsys):
    archive = tmp_path / "rgbd-scenes.tar"
    archive.write_bytes(make_tar(dataset_files(), mode="w"))
    cache = tmp_path / "cache"
    if where == "read-only":
        out, causes = read_only / "ext", _READ_ONLY
    elif where == "not a folder":
        (tmp_path / "file").write_text("")
        out, causes = tmp_path / "file" / "ext", (f"{tmp_path / 'file'} is not a folder",)
    else:
        out, causes = tmp_path / ("x" * 250), ("File name too long",)
    assert main(_download(archive, out, cache)) == 2
    _one_line_naming(capsys.readouterr().err, out, *causes)
    assert os.listdir(read_only) == []
    assert not cache.exists()  # refused before downloading


@pytest.mark.parametrize("where", ["read-only", "name too long"])
def test_rliac_prepare_names_an_output_it_cannot_write(where, read_only, tmp_path, capsys):
    from .test_cli import _real_config, _tiny_dataset

    _tiny_dataset(tmp_path / "ds", size=(480, 640), corridor=True)
    config = _real_config(tmp_path, ["desk_1"])
    if where == "read-only":
        out, causes = read_only / "dataset.json", _READ_ONLY
    else:
        out, causes = tmp_path / ("x" * 300 + ".json"), ("File name too long",)
    assert main(["prepare", "--config", str(config), "--out", str(out)]) == 2
    _one_line_naming(capsys.readouterr().err, out, *causes)
    assert os.listdir(read_only) == []


# --------------------------------------------------------------------------- configuration files


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("experiment: [a\n", "Config file is not valid JSON or YAML"),
        ("", "expected a mapping of keys at the top level"),
        ("- a\n- b\n", "expected a mapping of keys at the top level"),
    ],
    ids=["broken", "empty", "list"],
)
def test_bootstrap_run_names_a_broken_configuration_file(text, words, repo, tmp_path):
    import subprocess
    import sys

    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    env = dict(os.environ, RLIAC_VENV=str(Path(sys.executable).parent.parent))
    proc = subprocess.run(
        ["bash", str(repo / "bootstrap.sh"), "run", "-n", "--configfile", str(bad)],
        cwd=repo,
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert proc.returncode != 0
    assert f"rliac: error: {bad}: {words}" in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr and "Building DAG" not in proc.stdout + proc.stderr


@pytest.mark.parametrize("what", ["summary", "claims"])
@pytest.mark.parametrize("case", ["frames decrease", "time decreases", "repeated row", "cut"])
def test_a_run_table_that_cannot_be_right_is_refused(what, case, sweep, tmp_path, capsys):
    bad = sweep[1]
    lines = bad.read_text().split("\n")  # the text ends with a newline: lines[-1] == ""
    header = lines[0].split("\t")
    if case == "frames decrease":
        col = _edit_cell(bad, 15, "frames", "0")
        words = f"{bad}:15:{col}: column 'frames': 0 is less than"
    elif case == "time decreases":
        col = _edit_cell(bad, 9, "time_s", "0.5")
        words = f"{bad}:9:{col}: column 'time_s': 0.5 is less than"
    elif case == "repeated row":
        lines.insert(12, lines[11])
        bad.write_text("\n".join(lines))
        words = f"{bad}:13:{header.index('step') + 1}: column 'step':"
    else:  # cut inside the last number, no newline
        bad.write_text("\n".join(lines[:-1])[:-1])
        words = f"{bad}: the last line does not end with a newline"
    out = tmp_path / "out"
    assert main(_results(tmp_path, what)) == 2
    err = capsys.readouterr().err
    assert words in err, err
    assert "Traceback" not in err
    assert not out.exists() or os.listdir(out) == []


def test_a_run_table_with_a_column_it_does_not_know_is_read(sweep, tmp_path):
    from rliac.formats.runs import read_run_table, write_run_table

    table = read_run_table(sweep[0])
    table["distinct_frames"] = table["frames"]
    write_run_table(sweep[0], table)
    assert list(read_run_table(sweep[0])["distinct_frames"]) == list(table["frames"])
    assert main(_results(tmp_path, "summary")) == 0
