"""The data set's irregular files, made synthetically: a motion capture log without its Euler columns
and with a row the tracker lost, and a trial without metadata (003-0-test is both)."""
import numpy as np
import pytest

from validation import flags, load_trial, read_mocap
from validation.frames import quat_to_euler

from test_logs import make_trial  # noqa: E402  (tests/validation is on the path, as pytest puts it)


def test_a_mocap_log_without_euler_columns_gets_them_from_its_quaternion(tmp_path):
    make_trial(tmp_path, "003-1")
    full = read_mocap(tmp_path / "traj003-1_mocap.csv")
    lines = (tmp_path / "traj003-1_mocap.csv").read_text().splitlines()
    trimmed = [",".join(line.split(",")[:8]) for line in lines]
    (tmp_path / "bare_mocap.csv").write_text("\n".join(trimmed) + "\n")
    bare = read_mocap(tmp_path / "bare_mocap.csv")
    assert np.allclose(bare.rpy, quat_to_euler(bare.quat)) and np.allclose(bare.rpy, full.rpy, atol=1e-9)


def test_a_row_the_tracker_lost_is_left_out_and_counted(tmp_path):
    make_trial(tmp_path, "003-1")
    path = tmp_path / "traj003-1_mocap.csv"
    lines = path.read_text().splitlines()
    fields = lines[5].split(",")
    fields[2] = ""
    lines[5] = ",".join(fields)
    path.write_text("\n".join(lines) + "\n")
    mocap = read_mocap(path)
    assert mocap.dropped == 1 and len(mocap.t) == len(lines) - 2 and np.all(np.isfinite(mocap.position))
    assert any("1 mocap rows with an empty cell left out" in line for line in flags(load_trial(tmp_path, "003-1")))


def test_a_trial_without_metadata_starts_its_arm_at_its_first_joint_motion(tmp_path):
    make_trial(tmp_path, "003-0-test")
    (tmp_path / "metadata_003-0-test.yml").unlink()
    trial = load_trial(tmp_path, "003-0-test")
    assert 2.0 < trial.start_time < 3.0     # its arm starts at 2 s, smoothly: 0.01 rad from its pose at 2.5 s
    assert any("no metadata" in line for line in flags(trial))
