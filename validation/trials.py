"""A pool trial found by its ID: its logs, metadata and (for `_alt_` trials) the authors' simulation.

The data set's layout (`data_dir` is its `data/` folder, or the `hinsdale-data-2023/` folder itself):
`hinsdale-data-2023/traj<ID>_{mocap,imu,joint_states}.csv` (baselines: `<ID>_...csv`),
`hinsdale-data-2023/metadata_<ID>.yml` (a baseline has none; a trial without one, as 003-0-test, starts
its arm at the first joint motion, checks.motion_start, and says so), `sim_trajs/<ID>.csv`.
The family of a trial is the trajectory it repeats: `_alt_001-0` -> `alt_001`, `003-1` -> `003`
(`003-0-test` -> `003`); a baseline is its own family.
"""
import re
from dataclasses import dataclass, replace
from pathlib import Path

from .logs import (AuthorsSim, Imu, Joints, LogError, Mocap, read_authors_sim, read_imu, read_joints,
                   read_metadata, read_mocap)

LOGS = "hinsdale-data-2023"
SIMS = "sim_trajs"
_FAMILY = re.compile(r"^_?(alt_)?(\d+)-")


def family(trial_id):
    """The trajectory a trial repeats: '_alt_001-0' -> 'alt_001', '003-1' -> '003', 'baseline2' -> itself."""
    match = _FAMILY.match(trial_id)
    return (match.group(1) or "") + match.group(2) if match else trial_id


@dataclass(frozen=True)
class Trial:
    id: str
    family: str
    mocap: Mocap
    imu: Imu
    joints: Joints
    start_time: float | None        # s, trial clock: when the arm starts (None: a baseline, arm still)
    metadata: dict
    authors_sim: AuthorsSim | None  # the authors' simulation (only `_alt_` trials)

    @property
    def is_baseline(self):
        return self.start_time is None


def _folders(data_dir):
    data_dir = Path(data_dir)
    if (data_dir / LOGS).is_dir():
        return data_dir / LOGS, data_dir / SIMS
    if (data_dir / "data" / LOGS).is_dir():
        return data_dir / "data" / LOGS, data_dir / "data" / SIMS
    return data_dir, data_dir.parent / SIMS


def log_path(logs, trial_id, kind):
    """The `kind` log ('mocap', 'imu', 'joint_states') of a trial: traj<ID>_<kind>.csv, else <ID>_<kind>.csv."""
    for name in (f"traj{trial_id}_{kind}.csv", f"{trial_id}_{kind}.csv"):
        if (Path(logs) / name).is_file():
            return Path(logs) / name
    raise LogError(f"no {kind} log of trial {trial_id!r} (traj{trial_id}_{kind}.csv or {trial_id}_{kind}.csv)",
                   where=str(logs))


def trial_ids(data_dir):
    """Every trial ID that has a motion capture log in the data set (names only: nothing is read)."""
    logs, _ = _folders(data_dir)
    ids = {p.name[:-len("_mocap.csv")] for p in Path(logs).glob("*_mocap.csv")}
    return sorted(i[4:] if i.startswith("traj") else i for i in ids)


def load_trial(data_dir, trial_id):
    """A Trial with every log of `trial_id` read; a missing metadata file is an error except for a baseline."""
    logs, sims = _folders(data_dir)
    meta_path = logs / f"metadata_{trial_id}.yml"
    if meta_path.is_file():
        metadata = read_metadata(meta_path)
    else:                       # a baseline's arm is still; another trial's start is found in its joint log
        metadata = {"start_time": None, "no_metadata": not trial_id.startswith("baseline")}
    sim_path = sims / f"{trial_id}.csv"
    trial = Trial(trial_id, family(trial_id), read_mocap(log_path(logs, trial_id, "mocap")),
                  read_imu(log_path(logs, trial_id, "imu")), read_joints(log_path(logs, trial_id, "joint_states")),
                  metadata["start_time"], metadata, read_authors_sim(sim_path) if sim_path.is_file() else None)
    if metadata.get("no_metadata"):
        from .checks import motion_start

        trial = replace(trial, start_time=motion_start(trial))
    return trial
