"""Tests for the TUM trajectory format (rliac.formats.trajectory)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rliac.errors import DataError
from rliac.formats.trajectory import poses_to_tum_rows, read_tum, tum_rows_to_poses, write_tum


def _random_poses(n, seed=0):
    rng = np.random.default_rng(seed)
    poses = np.tile(np.eye(4), (n, 1, 1))
    poses[:, :3, :3] = Rotation.random(n, random_state=rng).as_matrix()
    poses[:, :3, 3] = rng.uniform(-5.0, 5.0, (n, 3))
    return poses


def test_round_trip_random_rotations(tmp_path):
    poses = _random_poses(50)
    timestamps_s = np.arange(50) / 30.0 + 1305031102.175304
    path = tmp_path / "traj.txt"
    write_tum(path, timestamps_s, poses)
    t_back, poses_back = read_tum(path)
    assert t_back.shape == (50,) and poses_back.shape == (50, 4, 4)
    assert t_back.dtype == np.float64 and poses_back.dtype == np.float64
    np.testing.assert_array_equal(t_back, timestamps_s)  # timestamps are exact
    np.testing.assert_allclose(poses_back, poses, rtol=0, atol=1e-6)


def test_file_layout(tmp_path):
    pose = np.eye(4)
    pose[:3, 3] = [0.5, -1.25, 2.0]
    pose[:3, :3] = Rotation.from_euler("z", 90, degrees=True).as_matrix()
    path = tmp_path / "one.txt"
    write_tum(path, np.array([0.1]), pose[None])
    lines = path.read_text().splitlines()
    assert lines[0].startswith("#")
    fields = [float(v) for v in lines[1].split()]
    assert len(fields) == 8
    assert fields[:4] == [0.1, 0.5, -1.25, 2.0]
    s = np.sqrt(0.5)
    np.testing.assert_allclose(fields[4:], [0.0, 0.0, s, s], atol=1e-12)  # qw last


def test_reads_comments_blank_lines_and_normalises(tmp_path):
    path = tmp_path / "t.txt"
    path.write_text("# a comment\n\n1.0 1 2 3 0 0 0 2\n  # indented comment\n2.0\t0 0 0 0 0 3 3\n")
    t, poses = read_tum(path)
    np.testing.assert_array_equal(t, [1.0, 2.0])
    np.testing.assert_allclose(poses[0], [[1, 0, 0, 1], [0, 1, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]])
    expected = Rotation.from_euler("z", 90, degrees=True).as_matrix()
    np.testing.assert_allclose(poses[1][:3, :3], expected, atol=1e-12)


@pytest.mark.parametrize(
    "bad_line",
    [
        "1.0 1 2 3 0 0 0",
        "1.0 1 2 3 0 0 0 1 9",
        "1.0 1 2 x 0 0 0 1",
        "1.0 1 2 3 0 0 0 0",
        "1.0 nan 2 3 0 0 0 1",
    ],
)
def test_malformed_line_reports_line_number(tmp_path, bad_line):
    path = tmp_path / "bad.txt"
    path.write_text(f"# header\n0.0 0 0 0 0 0 0 1\n\n{bad_line}\n")
    with pytest.raises(DataError, match=r"bad\.txt:4\b"):
        read_tum(path)


def test_missing_file(tmp_path):
    with pytest.raises(DataError, match="absent.txt"):
        read_tum(tmp_path / "absent.txt")


def test_empty_trajectory(tmp_path):
    path = tmp_path / "empty.txt"
    write_tum(path, np.zeros(0), np.zeros((0, 4, 4)))
    t, poses = read_tum(path)
    assert t.shape == (0,) and poses.shape == (0, 4, 4)


def test_write_rejects_bad_input(tmp_path):
    path = tmp_path / "x.txt"
    with pytest.raises(ValueError):
        write_tum(path, np.zeros(2), _random_poses(3))
    with pytest.raises(ValueError):
        write_tum(path, np.zeros(1), np.zeros((1, 3, 4)))
    scaled = np.eye(4)[None] * 2.0
    scaled[0, 3, 3] = 1.0
    with pytest.raises(ValueError):
        write_tum(path, np.zeros(1), scaled)
    reflection = np.diag([1.0, 1.0, -1.0, 1.0])[None]
    with pytest.raises(ValueError):
        write_tum(path, np.zeros(1), reflection)
    assert not path.exists()


def test_rows_conversion_inverse():
    poses = _random_poses(10, seed=3)
    rows = poses_to_tum_rows(poses)
    assert rows.shape == (10, 7)
    assert np.all(rows[:, 6] >= 0)
    np.testing.assert_allclose(np.linalg.norm(rows[:, 3:], axis=1), 1.0)
    np.testing.assert_allclose(tum_rows_to_poses(rows), poses, atol=1e-12)
