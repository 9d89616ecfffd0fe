"""FMI 2.0 slave of the arm's reference (schedule.ArmPlan): q_ref_1 .. q_ref_4 and grip at the unit's time.

The object's believed position, the vehicle's planned pose at the grasp (default: the pause of the 1 kg
sampling path, section 3.4), the poses' timing and the stowed pose are parameters; the reach pose is
found by inverse kinematics when the unit leaves initialisation (a pose out of reach, or a move faster
than the servos, is an error there, naming what to change).
"""
import numpy as np

from ..common.fmi import UnitSlave
from ..common.sname import ETA, ETA_UNITS
from .data import N_JOINTS, ArmData
from .schedule import GRASP_POSE, OBJECT, STOW, ArmPlan

ARM = ArmData.from_yaml()
TIMES = [  # name, default s, description
    ("t_deploy", 45.0, "start of the deployment from the stowed pose (a swing of joint E if it must turn, "
                       "then the unfolding above the object)"),
    ("swing_time", 13.0, "duration of the swing of joint E between stowed and deployed (when they differ)"),
    ("unfold_time", 12.0, "duration of the unfolding to the pose above the object"),
    ("t_reach", 63.0, "start of the reach from above the object onto it"),
    ("reach_time", 6.0, "duration of the reach"),
    ("t_grip", 71.0, "time at which the jaws close"),
    ("t_lift", 73.0, "start of the lift back above the object"),
    ("lift_time", 4.0, "duration of the lift"),
    ("t_stow", 78.0, "start of the folding back to the stowed pose"),
]


class ArmReference(UnitSlave):
    """Joint references and the jaw command of a pick-up: stow, deploy, reach, grip, lift, stow."""

    description = ("Reference of the Reach Alpha 5 for a pick-up: rest-to-rest joint moves from the stowed "
                   "pose to above the object, onto it (inverse kinematics), the grip, the lift and back")
    default_stop = 110.0

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        par = self.parameter
        for axis, value in zip("xyz", OBJECT):
            par(f"object_{axis}", value, f"believed position of the object, {axis} (NED)", "m")
        for name, value, unit in zip(ETA, GRASP_POSE, ETA_UNITS):
            par(f"{name}_grasp", value, f"vehicle's planned {name} at the grasp (NED)", unit)
        for name, value, description in TIMES:
            par(name, value, description, "s", min=0.0)
        par("fold_time", 12.0, "duration of the folding from above the object to the stowed shape", "s",
            min=0.0)
        par("approach_height", 0.06, "height above the object of the pose before the reach and after the lift",
            "m")
        for j, value in enumerate(STOW, start=1):
            par(f"q_stow_{j}", value, f"stowed angle of joint {j} (E, D, C, B)", "rad")
        self.plan = None
        self.values = np.array(STOW + (0.0,))
        self.outputs([f"q_ref_{j}" for j in range(1, N_JOINTS + 1)], lambda: self.values[:N_JOINTS],
                     "position reference of joint {i} (E, D, C, B)", "rad", depends_on=())
        self.outputs(["grip"], lambda: self.values[N_JOINTS:], "jaw command: 0 open, 1 closed", "1", depends_on=())

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.start_time = start_time

    def exit_initialization_mode(self):
        p = self.par
        times = {name: p[name] for name, *_ in TIMES}
        times["fold_time"] = p["fold_time"]
        self.plan = ArmPlan(ARM, [p[f"q_stow_{j}"] for j in range(1, N_JOINTS + 1)],
                            [p[f"object_{a}"] for a in "xyz"], [p[f"{n}_grasp"] for n in ETA],
                            times, p["approach_height"])
        start = getattr(self, "start_time", 0.0)
        self._evaluate(start, self.plan.grip(start))

    def _evaluate(self, t, grip):
        self.values = np.concatenate((self.plan.q_ref(t), [grip]))

    def step(self, current_time, step_size):
        """The joint references at the host's time (continuous moves); the grip, a switch, from the first
        grid point at or after t_grip (common/clock.py), not from a float time compared."""
        self._evaluate(current_time + step_size, float(self.clock.reached(self.plan.t_grip)))
