"""Validation against the Hinsdale 2023 pool trials of a BlueROV2 with a Reach Alpha arm (thrusters off,
only the arm moving): reading the logs (logs.py, trials.py), frames (frames.py), the arm's prescribed
motion (joints.py) and the checks of a trial's data (checks.py: flips, gaps, duplicates, arm start)."""
from .checks import (arm_start, authors_sim_offset, clean_span, detect_duplicates, detect_flips, detect_gaps,
                     duplicate_flags, flags, motion_start)
from .frames import interpolate_attitude, ned_pose
from .joints import PrescribedMotion, model_joints, prescribed_motion
from .logs import (AuthorsSim, Imu, Joints, LogError, Mocap, read_authors_sim, read_imu, read_joints,
                   read_metadata, read_mocap)
from .trials import Trial, family, load_trial, trial_ids

__all__ = ["AuthorsSim", "Imu", "Joints", "LogError", "Mocap", "PrescribedMotion", "Trial", "arm_start",
           "authors_sim_offset", "clean_span", "detect_duplicates", "detect_flips", "detect_gaps",
           "duplicate_flags", "family", "flags", "interpolate_attitude", "load_trial", "model_joints",
           "motion_start", "ned_pose", "prescribed_motion", "read_authors_sim", "read_imu", "read_joints",
           "read_metadata", "read_mocap", "trial_ids"]
