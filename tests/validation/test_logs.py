"""Reading the pool logs (errors with file and line), trials by ID, the arm's prescribed motion, and the
checks: flips, gaps, duplicates, arm start. Synthetic logs always; the dev trials when the data set is at
/work/data."""
import shutil
from pathlib import Path

import numpy as np
import pytest

from validation import (LogError, checks, detect_duplicates, detect_flips, detect_gaps, family, flags,
                        load_trial, prescribed_motion, read_joints, read_metadata, read_mocap)
from validation.frames import euler_to_matrix, matrix_to_quat
from validation.joints import smooth

DATA = Path("/work/data/data")
needs_data = pytest.mark.skipif(not DATA.is_dir(), reason="the data set is not at /work/data")
DEV = ("_alt_001-0 _alt_001-1 _alt_001-2 _alt_002-0 _alt_002-1 _alt_008-0 _alt_008-1 _alt_008-2 _alt_009-0 "
       "_alt_009-1 _alt_011-0 _alt_011-1 _alt_011-2 003-0 003-1 004-0 004-1 005-0 005-1 005-2 005-3 006-0 "
       "006-1 006-2 006-3 006-4 009-0 009-1 012-0 012-1 012-2 012-3 014-0 014-1 014-2 015-0 015-1 "
       "baseline1 baseline2 baseline3").split()
MOCAP = "time_secs,x_pose,y_pose,z_pose,x_ori,y_ori,z_ori,w_ori,roll,pitch,yaw"
JOINTS = "time_secs," + ",".join(f"axis_{a}_pos" for a in "abcde") + "," + ",".join(f"axis_{a}_vel" for a in "abcde")
IMU = "time_secs,x_ori,y_ori,z_ori,w_ori,x_angvel,y_angvel,z_angvel,x_linacc,y_linacc,z_linacc"


def write(path, header, table):
    np.savetxt(path, table, delimiter=",", header=header, comments="", fmt="%.12g")
    return path


def mocap_table(t, euler):
    q = matrix_to_quat(euler_to_matrix(euler))
    return np.column_stack([t, np.zeros((len(t), 2)), 0.5 + 0 * t, q, euler])


def joint_table(t, q):
    """axis_a..e positions (axis_a the jaw, still), velocities by finite differences."""
    pos = np.column_stack([0 * t, q[:, 3], q[:, 2], q[:, 1], q[:, 0]])
    return np.column_stack([t, pos, np.gradient(pos, t, axis=0)])


def make_trial(folder, trial_id, t_shift=0.0, flip_at=None, seed=0, speed=0.5):
    """A synthetic trial (traj<ID>_*.csv and metadata) in folder: the arm moves from 2 s (starting smoothly:
    q_k = k + 0.3 (1 - cos(speed (t - 2))) (k + 1) / 4)."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 20.0, 0.01) + t_shift
    euler = np.column_stack([0.05 * np.sin(t), 0.03 * np.cos(0.7 * t), 1.0 + 0 * t])
    if flip_at is not None:
        k = (t >= flip_at) & (t < flip_at + 0.2)
        euler[k, 1] += np.radians(80.0)
    write(folder / f"traj{trial_id}_mocap.csv", MOCAP, mocap_table(t, euler))
    tj = np.arange(0.0, 20.0, 1 / 45.6) + t_shift
    phase = np.clip(tj - t_shift - 2.0, 0, None)
    q = np.column_stack([k + 0.3 * (1 - np.cos(speed * phase)) * (k + 1) / 4 for k in range(4)])
    q += rng.normal(0, 1e-4, q.shape)
    write(folder / f"traj{trial_id}_joint_states.csv", JOINTS, joint_table(tj, q))
    ti = np.arange(0.0, 20.0, 0.05) + t_shift
    write(folder / f"traj{trial_id}_imu.csv", IMU, np.column_stack([ti, np.tile([0, 0, 0, 1.0], (len(ti), 1)),
                                                                   np.zeros((len(ti), 6))]))
    (folder / f"metadata_{trial_id}.yml").write_text(f"start_time: {2.0 + t_shift}\n")
    return folder


def test_read_and_errors(tmp_path):
    path = write(tmp_path / "a_mocap.csv", MOCAP, mocap_table(np.arange(3.0), np.zeros((3, 3))))
    m = read_mocap(path)
    assert m.t.tolist() == [0, 1, 2] and m.quat.shape == (3, 4) and np.allclose(m.quat[:, 3], 1)
    lines = path.read_text().splitlines()
    (tmp_path / "bad.csv").write_text("\n".join(lines[:2] + [lines[2].replace("0", "x", 1)] + lines[3:]))
    with pytest.raises(LogError, match=r"bad.csv:3.*not a number"):
        read_mocap(tmp_path / "bad.csv")
    (tmp_path / "short.csv").write_text("\n".join(lines[:3] + [lines[3].rsplit(",", 1)[0]]))
    with pytest.raises(LogError, match=r"short.csv:4.*10 fields"):
        read_mocap(tmp_path / "short.csv")
    with pytest.raises(LogError, match=r"a_mocap.csv:1: no column axis_a_pos"):
        read_joints(path)
    with pytest.raises(LogError, match="cannot read"):
        read_mocap(tmp_path / "missing.csv")
    (tmp_path / "m.yml").write_text("start_time: fast\n")
    with pytest.raises(LogError, match="start_time is not a number"):
        read_metadata(tmp_path / "m.yml")


def test_family():
    assert [family(i) for i in ("_alt_001-0", "003-1", "003-0-test", "baseline2")] == \
        ["alt_001", "003", "003", "baseline2"]


def test_load_trial_and_missing_file(tmp_path):
    make_trial(tmp_path, "_alt_999-1")
    trial = load_trial(tmp_path, "_alt_999-1")
    assert trial.family == "alt_999" and trial.start_time == 2.0 and trial.authors_sim is None
    (tmp_path / "traj_alt_999-1_imu.csv").unlink()
    with pytest.raises(LogError, match="no imu log"):
        load_trial(tmp_path, "_alt_999-1")


def test_synthetic_flip_and_clean_span(tmp_path):
    trial = load_trial(make_trial(tmp_path, "001-0", flip_at=12.3), "001-0")
    (a, b, kind, size), = detect_flips(trial)
    assert a == pytest.approx(12.3, abs=0.011) and b == pytest.approx(12.49, abs=0.011)
    assert kind == "pitch" and size == pytest.approx(80.0, abs=3.0)
    assert checks.clean_span(trial) == pytest.approx((0.0, 12.29), abs=0.011)
    assert any("mocap flip at 12.30-12.49 s (pitch jump" in line and "scored on 0.00-12.29 s" in line
               for line in flags(trial))


def test_gaps():
    t = np.concatenate([np.arange(0, 5, 0.01), np.arange(5.5, 8, 0.01)])
    (a, b), = detect_gaps(t)
    assert a == pytest.approx(4.99) and b == pytest.approx(5.5)
    assert detect_gaps(np.arange(0, 5, 0.01)) == []


def test_synthetic_duplicate_is_flagged(tmp_path):
    make_trial(tmp_path, "003-1", seed=1)
    make_trial(tmp_path, "003-0-test", t_shift=3.0, seed=1)
    make_trial(tmp_path, "004-0", seed=2, speed=0.8)
    trials = [load_trial(tmp_path, i) for i in ("003-1", "003-0-test", "004-0")]
    (a, b, shift, r), = detect_duplicates(trials)
    assert (a, b) == ("003-1", "003-0-test") and shift == pytest.approx(3.0, abs=0.05) and r > 0.9999
    assert checks.duplicate_flags([(a, b, shift, r)])[0].startswith("003-1 and 003-0-test are one recording")


def test_spline_derivatives_of_a_quintic():
    t = np.linspace(0.0, 4.0, 200)
    c = [0.02, -0.1, 0.3, 0.5, -0.2, 0.1]                  # q = sum c_k t^k
    poly = np.polynomial.Polynomial(c)
    s = smooth(t, poly(t), 1e-9)
    assert np.allclose(s(t), poly(t), atol=1e-7)
    assert np.allclose(s.derivative()(t), poly.deriv()(t), atol=1e-5)
    assert np.allclose(s.derivative(2)(t), poly.deriv(2)(t), atol=1e-3)


def test_prescribed_motion_csv(tmp_path):
    trial = load_trial(make_trial(tmp_path, "005-0"), "005-0")
    pm = prescribed_motion(trial.joints, rate=200.0)
    assert np.allclose(np.diff(pm.t), 0.005) and pm.q.shape == pm.qdd.shape == (len(pm.t), 4)
    assert np.all(pm.position_rms < 1e-3)
    pm.write_csv(tmp_path / "q.csv")
    header = (tmp_path / "q.csv").read_text().splitlines()[0]
    assert header == "time," + ",".join(f"{p}_{i}" for p in ("q", "qd", "qdd") for i in range(1, 5))
    assert 2.0 < checks.motion_start(trial) < 3.2         # 0.01 rad: 1.04 s into the slow start


@needs_data
def test_dev_trial_prescribed_motion_matches_recorded_velocity():
    pm = prescribed_motion(load_trial(DATA, "_alt_001-0").joints)
    assert np.all(pm.velocity_rms < 0.05) and np.all(pm.position_rms < 0.01)


@needs_data
def test_dev_set_checks():
    trials = [load_trial(DATA, i) for i in DEV]
    assert detect_duplicates(trials) == []
    flipped = {t.id for t in trials if detect_flips(t)}
    assert flipped == {"baseline2", "baseline3"}
    for t in trials:
        if t.start_time is not None:            # the first move > 0.01 rad is 0.2-1.8 s after start_time
            assert 0.0 < checks.motion_start(t) - t.start_time < 2.0
        if t.authors_sim is not None:           # their time_secs is the trial's clock
            shift, rms = checks.authors_sim_offset(t, search=0.3, step=0.05)
            assert abs(shift) < 1e-3 and rms < 1e-9
