"""Readers of the Hinsdale 2023 pool logs (hkolano/UVMS-SysID-with-EAs, MIT, (c) 2023 Hannah Kolano).

Every log is a CSV with a header line and one sample a line, `time_secs` first (s, on the trial's own
clock). The readers keep the recorded numbers and frames as they are (frames.py converts them):

- motion capture (`_mocap.csv`, about 78-100 Hz): position in the pool's z-up world (m), the body's
  attitude (FLU: x forward, y left, z up) as a quaternion in x, y, z, w order, and the file's own
  roll, pitch, yaw (rad, zyx Euler angles of that quaternion);
- IMU (`_imu.csv`, 20 Hz): quaternion x..w, angular velocity (rad/s), linear acceleration (m/s^2);
- joints (`_joint_states.csv`, 45.6 Hz): axis_a..axis_e positions (rad) and velocities (rad/s);
- metadata (`metadata_<ID>.yml`): `start_time`, when the arm starts (s, trial clock; absent for the
  baselines, whose arm is still);
- the authors' simulation (`sim_trajs/<ID>.csv`, only `_alt_` trials): its `time_secs` is already on
  the trial's clock, their 10 s of settling cut off (measured on the 13 dev `_alt_` trials: their axis_*
  columns are the recorded joint positions at those times, RMS below 1e-12 rad; a 10 s shift leaves 0.7-1.9
  rad; checks.authors_sim_offset measures it on any trial). Their roll and pitch are the mocap's
  convention (FLU zyx): 0.3-1.7 deg RMS from the mocap's, 6-14 deg with the pitch negated.

A missing file or column, or a bad number, is a LogError naming the file and line; only the motion
capture may have empty cells (a sample the tracker lost): such rows are left out and counted.
"""
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from ruamel.yaml import YAML

from cosim.errors import CosimError

AXES = ("a", "b", "c", "d", "e")        # axis_a is the jaw


class LogError(CosimError):
    """A log that cannot be read: the file (and line) and what is wrong with it."""


@dataclass(frozen=True)
class Mocap:
    path: Path
    t: np.ndarray           # (N,) s
    position: np.ndarray    # (N, 3) m, pool frame, z up
    quat: np.ndarray        # (N, 4) x, y, z, w: z-up world <- FLU body
    rpy: np.ndarray         # (N, 3) rad, the file's roll, pitch, yaw
    dropped: int = 0        # rows with an empty cell (the tracker lost the body): left out


@dataclass(frozen=True)
class Imu:
    path: Path
    t: np.ndarray           # (N,) s
    quat: np.ndarray        # (N, 4) x, y, z, w
    angvel: np.ndarray      # (N, 3) rad/s
    linacc: np.ndarray      # (N, 3) m/s^2


@dataclass(frozen=True)
class Joints:
    path: Path
    t: np.ndarray           # (N,) s
    pos: np.ndarray         # (N, 5) rad, axis_a..axis_e
    vel: np.ndarray         # (N, 5) rad/s, axis_a..axis_e


@dataclass(frozen=True)
class AuthorsSim:
    path: Path
    t: np.ndarray           # (N,) s, trial clock
    qs: np.ndarray          # (N, 10) their generalised positions qs1..qs10
    vs: np.ndarray          # (N, 10) their generalised velocities vs1..vs10
    roll: np.ndarray        # (N,) rad, FLU zyx: the IMU's MEASURED roll at these times, not the simulation
    pitch: np.ndarray       # (N,) rad, likewise measured (the simulated attitude is qs[:, 0:3], FLU zyx)
    pos: np.ndarray         # (N, 5) rad, axis_a..axis_e
    vel: np.ndarray         # (N, 5) rad/s


def read_csv(path, columns, optional=(), empty=False):
    """{name: (N,) float array} of the named `columns` of a CSV with a header line, and of those of
    `optional` it has; with `empty`, an empty cell is NaN (else it is an error naming its line)."""
    path = Path(path)
    try:
        text = path.read_text().replace("\r", "")
    except OSError as exc:
        raise LogError(f"cannot read the log: {exc.strerror}", where=str(path)) from None
    header, _, body = text.partition("\n")
    names = [n.strip() for n in header.split(",")]
    missing = [c for c in columns if c not in names]
    if missing:
        raise LogError(f"no column {', '.join(missing)} (the header has {', '.join(names)})",
                       where=f"{path}:1")
    body = body.strip()
    rows = body.count("\n") + 1 if body else 0
    try:
        fields = body.replace("\n", ",").split(",")
        if empty:
            fields = [f if f.strip() else "nan" for f in fields]
        values = np.array(fields, dtype=float) if rows else np.empty(0)
        ok = values.size == rows * len(names)
    except ValueError:
        ok = False
    if not ok:
        _raise_bad_line(path, body, len(names))
    table = values.reshape(rows, len(names))
    return {c: table[:, names.index(c)] for c in tuple(columns) + tuple(c for c in optional if c in names)}


def _raise_bad_line(path, body, width):
    for number, line in enumerate(body.split("\n"), start=2):
        fields = line.split(",")
        if len(fields) != width:
            raise LogError(f"{len(fields)} fields where the header has {width}", where=f"{path}:{number}")
        for field in fields:
            try:
                float(field)
            except ValueError:
                raise LogError(f"not a number: {field.strip()!r}", where=f"{path}:{number}") from None
    raise LogError("unreadable", where=str(path))


def _stack(table, names):
    return np.column_stack([table[n] for n in names])


def read_mocap(path):
    """The motion capture log: a Mocap (pool z-up world, FLU body, quaternion x, y, z, w). A log without
    the roll, pitch, yaw columns (one of the data set's has none) gets them from its quaternion: the zyx
    angles, which the other logs' columns are (to 1e-6 rad)."""
    from .frames import quat_to_euler

    pose, ori, euler = ("x_pose", "y_pose", "z_pose"), ("x_ori", "y_ori", "z_ori", "w_ori"), ("roll", "pitch", "yaw")
    table = read_csv(path, ("time_secs",) + pose + ori, optional=euler, empty=True)
    quat, position = _stack(table, ori), _stack(table, pose)
    rpy = _stack(table, euler) if all(n in table for n in euler) else quat_to_euler(quat)
    whole = np.all(np.isfinite(np.column_stack([table["time_secs"], position, quat])), axis=1)
    return Mocap(Path(path), table["time_secs"][whole], position[whole], quat[whole], rpy[whole],
                 int(np.sum(~whole)))


def read_imu(path):
    """The IMU log: an Imu (quaternion x, y, z, w, angular velocity, linear acceleration)."""
    ori = ("x_ori", "y_ori", "z_ori", "w_ori")
    gyro, acc = tuple(f"{a}_angvel" for a in "xyz"), tuple(f"{a}_linacc" for a in "xyz")
    table = read_csv(path, ("time_secs",) + ori + gyro + acc)
    return Imu(Path(path), table["time_secs"], _stack(table, ori), _stack(table, gyro), _stack(table, acc))


def read_joints(path):
    """The joint log: a Joints (axis_a..axis_e positions in rad and velocities in rad/s, as recorded)."""
    pos, vel = tuple(f"axis_{a}_pos" for a in AXES), tuple(f"axis_{a}_vel" for a in AXES)
    table = read_csv(path, ("time_secs",) + pos + vel)
    return Joints(Path(path), table["time_secs"], _stack(table, pos), _stack(table, vel))


def read_metadata(path):
    """The trial's metadata as a dict; `start_time` (s, trial clock) is None when the file has none."""
    path = Path(path)
    try:
        data = YAML(typ="safe").load(path.read_text()) or {}
    except OSError as exc:
        raise LogError(f"cannot read the metadata: {exc.strerror}", where=str(path)) from None
    except Exception as exc:        # ruamel's parser errors carry the line in their text
        raise LogError(f"not YAML: {exc}", where=str(path)) from None
    if not isinstance(data, dict):
        raise LogError("not a mapping", where=str(path))
    start = data.get("start_time")
    if start is not None and not isinstance(start, (int, float)):
        raise LogError(f"start_time is not a number: {start!r}", where=str(path))
    return {**data, "start_time": None if start is None else float(start)}


def read_authors_sim(path):
    """The authors' simulation of an `_alt_` trial: an AuthorsSim (its `t` on the trial's clock)."""
    qs, vs = tuple(f"qs{i}" for i in range(1, 11)), tuple(f"vs{i}" for i in range(1, 11))
    pos, vel = tuple(f"axis_{a}_pos" for a in AXES), tuple(f"axis_{a}_vel" for a in AXES)
    table = read_csv(path, qs + vs + ("time_secs", "roll", "pitch") + pos + vel)
    return AuthorsSim(Path(path), table["time_secs"], _stack(table, qs), _stack(table, vs),
                      table["roll"], table["pitch"], _stack(table, pos), _stack(table, vel))
