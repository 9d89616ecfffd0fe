"""The arm's reference (docs/manipulator.md, "Reference"): joint trajectories through the poses of a
pick-up, stow -> (swing out) -> unfold -> reach -> grip -> lift -> fold -> (swing back), each move a
rest-to-rest quintic (the path's smooth step, section 3.4, fmus/common/profiles.py), checked against the servos' rate limit.
The swings turn joint E alone between the stowed and the deployed azimuth; they are left out when the
two are the same (the default stow lies flat under the bow, already facing the object).

The reach pose is found by inverse kinematics (kinematics.inverse_kinematics, M3): the jaw centre on the
object for the vehicle at the pose it is planned to hold at the grasp (the path's pause); the pre-grasp
pose puts it `approach_height` above the object (NED), and lifting returns there with the object.
"""
import math

import numpy as np

from ..common.kinematics import R_zyx
from ..common.profiles import smooth_step
from .kinematics import inverse_kinematics

STOW = (math.pi, 1.35, 2.85, 0.0)   # rad: flat under the bow, the jaw forward (docs/manipulator.md)
GRASP_POSE = (4.4, 0.0, 5.3, 0.0, math.radians(-15.0), 0.0)   # the 1 kg path's pause (fmus/reference)
NOMINAL_REACH = (0.45, 0.0, 0.30)   # m, vehicle frame: the jaw at the grasp (the lumped grip point of the vehicle)
OBJECT = (4.757, 0.0, 5.706)        # m NED: where GRASP_POSE and NOMINAL_REACH put the jaw (to the mm)
PEAK_RATE = 1.875                   # max of s'(tau) of the quintic smooth step: peak rate = 1.875 dq / T
REACH_GUESS = (math.pi, 1.2, 1.5, 0.0)   # the elbow-up branch in front of the bow
SAME_AZIMUTH = 1e-6                 # rad: a deployed joint E this close to the stowed one needs no swing


class ArmPlan:
    """q_ref(t) through the pick-up's poses and grip(t); `moves` lists (name, start, duration, q_from, q_to).

    times: dict with t_deploy, swing_time, unfold_time, t_reach, reach_time, t_grip, t_lift, lift_time,
    t_stow, fold_time (s). object_ned: where the object is believed to lie; grasp_eta: the vehicle's
    planned pose at the grasp.
    """

    def __init__(self, arm, stow, object_ned, grasp_eta, times, approach_height):
        stow = np.clip(np.asarray(stow, dtype=float), arm.q_min, arm.q_max)
        grasp_eta = np.asarray(grasp_eta, dtype=float)
        R = R_zyx(*grasp_eta[3:6])
        to_body = lambda ned: R.T @ (np.asarray(ned, dtype=float) - grasp_eta[:3])      # noqa: E731
        above = np.asarray(object_ned, dtype=float) - np.array([0.0, 0.0, approach_height])
        guess = np.array(REACH_GUESS[:3] + (stow[3],))
        try:
            self.q_reach = inverse_kinematics(arm, to_body(object_ned), guess)
            self.q_above = inverse_kinematics(arm, to_body(above), self.q_reach)
        except ValueError as exc:
            raise ValueError(f"the arm's reference: {exc} (object at NED {list(np.round(object_ned, 3))}, "
                             f"vehicle planned at {list(np.round(grasp_eta, 3))}); move the object or the "
                             f"path's pick-up point") from None
        if abs(self.q_above[0] - stow[0]) < SAME_AZIMUTH:     # joint E turns only when it must
            self.q_reach[0] = self.q_above[0] = stow[0]
        swung = stow.copy()
        swung[0] = self.q_above[0]
        t = times
        swing = t["swing_time"] if swung[0] != stow[0] else 0.0
        self.moves = [
            ("swing out", t["t_deploy"], swing, stow, swung),
            ("unfold", t["t_deploy"] + swing, t["unfold_time"], swung, self.q_above),
            ("reach", t["t_reach"], t["reach_time"], self.q_above, self.q_reach),
            ("lift", t["t_lift"], t["lift_time"], self.q_reach, self.q_above),
            ("fold", t["t_stow"], t["fold_time"], self.q_above, swung),
            ("swing back", t["t_stow"] + t["fold_time"], swing, swung, stow),
        ]
        self.moves = [move for move in self.moves if move[2] > 0.0 or move[0] not in ("swing out", "swing back")]
        self.t_grip = float(t["t_grip"])
        self.stow = stow
        self._check(arm)

    def _check(self, arm):
        end = -math.inf
        for name, start, duration, q_from, q_to in self.moves:
            if not duration > 0.0:
                raise ValueError(f"the arm's '{name}' move needs a duration > 0 s, got {duration}")
            if start < end - 1e-12:
                raise ValueError(f"the arm's '{name}' move starts at {start:g} s, before the previous move ends "
                                 f"at {end:g} s")
            end = start + duration
            rate = PEAK_RATE * np.abs(q_to - q_from) / duration
            worst = int(np.argmax(rate))
            if rate[worst] > arm.rate_limit:
                raise ValueError(
                    f"the arm's '{name}' move ({start:g} s, {duration:g} s) turns joint {worst + 1} at up to "
                    f"{rate[worst]:.3f} rad/s, above the servos' {arm.rate_limit:g} rad/s; give it at least "
                    f"{PEAK_RATE * abs(q_to[worst] - q_from[worst]) / arm.rate_limit:.2f} s")
        timing = {name: (start, start + duration) for name, start, duration, *_ in self.moves}
        reach_end, lift_start = timing["reach"][1], timing["lift"][0]
        if not reach_end <= self.t_grip <= lift_start:
            raise ValueError(f"the grip at {self.t_grip:g} s must come after the reach ends ({reach_end:g} s) "
                             f"and before the lift starts ({lift_start:g} s)")

    def q_ref(self, t):
        """The joint references at time t."""
        q = self.stow
        for _, start, duration, q_from, q_to in self.moves:
            if t >= start:
                q = q_from + (q_to - q_from) * smooth_step((t - start) / duration)[0]
        return q

    def grip(self, t):
        """1 (closed) from t_grip on, else 0."""
        return 1.0 if t >= self.t_grip else 0.0
