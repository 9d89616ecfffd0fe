"""Validation against the Hinsdale 2023 pool trials of a BlueROV2 with a Reach Alpha arm (thrusters off,
only the arm moving): reading the logs (logs.py, trials.py), frames (frames.py), the arm's prescribed
motion (joints.py) and the checks of a trial's data (checks.py: flips, gaps, duplicates, arm start)."""
from .logs import (AuthorsSim, Imu, Joints, LogError, Mocap, read_authors_sim, read_imu, read_joints,
                   read_metadata, read_mocap)
from .trials import Trial, family, load_trial, trial_ids

__all__ = ["AuthorsSim", "Imu", "Joints", "LogError", "Mocap", "Trial", "family", "load_trial",
           "read_authors_sim", "read_imu", "read_joints", "read_metadata", "read_mocap", "trial_ids"]
