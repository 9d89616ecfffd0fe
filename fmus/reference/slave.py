"""FMI 2.0 slave of the sampling flight path of section 3.4 (model.SamplingPath).

Outputs eta_r (x_r .. psi_r) and its first and second derivatives at the unit's current time: after a
step from t to t + h, the path at t + h. The geometry and timing are parameters.
"""
import inspect
import math

from ..common.fmi import UnitSlave
from ..common.sname import ACC_UNITS, ETA, ETA_UNITS, NU_UNITS
from .model import SamplingPath

UNITS = (ETA_UNITS, NU_UNITS, ACC_UNITS)
DEFAULTS = SamplingPath()
_DEFAULT_ARGS = {name: p.default for name, p in inspect.signature(SamplingPath).parameters.items()}
_DEFAULT_ARGS.update(zip(("x_start", "y_start", "z_start"), _DEFAULT_ARGS.pop("start")))

DURATION = {"min": 0.0}                  # > 0: SamplingPath refuses 0
PARAMETERS = [  # name, unit, description, bounds; defaults are SamplingPath's
    ("x_start", "m", "north of the upper starting point (NED)", {}),
    ("y_start", "m", "east of the upper starting point (NED)", {}),
    ("z_start", "m", "depth of the upper starting point (NED, z down)", {}),
    ("heading", "rad", "yaw psi along the approach", {}),
    ("approach_run", "m", "horizontal travel from the start to the pick-up point", {}),
    ("approach_drop", "m", "vertical travel (down) from the start to the pick-up point", {}),
    ("pitch", "rad", "pitch theta_r while approaching and paused (bow down < 0; |pitch| < 60 deg)",
     {"min": -math.pi / 3, "max": math.pi / 3}),
    ("turn_angle", "rad", "yaw turned on the spot at the end, back onto the first stretch", {}),
    ("hold_time", "s", "hold at the start (commissioning) before the approach", DURATION),
    ("approach_time", "s", "duration of the rectilinear approach (velocity vanishing at its end)", DURATION),
    ("pause_time", "s", "pause at the pick-up point while the object is seized", DURATION),
    ("retreat_time", "s", "duration of the backward retreat to the start", DURATION),
    ("turn_time", "s", "duration of the turn on the spot", DURATION),
    ("pitch_time", "s", "duration of the pitch change at the start of the approach and end of the retreat",
     DURATION),
]


class Reference(UnitSlave):
    """Sampling path: approach, pause for the pick-up, retreat, turn (section 3.4)."""

    description = ("Reference flight path for sampling (section 3.4): rectilinear approach with vanishing "
                   "velocity and nonzero pitch, pause while the object is seized, backward retreat, turn on "
                   "the spot; eta_r and its first two derivatives, analytic and continuous")
    default_stop = DEFAULTS.end_time

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for name, unit, description, bounds in PARAMETERS:
            self.parameter(name, _DEFAULT_ARGS[name], description, unit, **bounds)
        self.path = DEFAULTS
        self.values = DEFAULTS.evaluate(0.0)
        flat = self._flat                  # one bound method: every output gathered in one read
        for order, suffix in enumerate(("_r", "_r_dot", "_r_ddot")):
            self.outputs([f"{n}{suffix}" for n in ETA], flat,
                         ("reference eta_r", "first derivative of eta_r", "second derivative of eta_r")[order],
                         UNITS[order], depends_on=(), offset=6 * order)   # a function of time only

    def _flat(self):
        """[eta_r, eta_r_dot, eta_r_ddot] as one array of 18 (one read for every output)."""
        return self.values.reshape(-1)

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.start_time = start_time

    def exit_initialization_mode(self):
        p = self.par
        self.path = SamplingPath(start=(p["x_start"], p["y_start"], p["z_start"]),
                                 **{name: p[name] for name, *_ in PARAMETERS if not name.endswith("_start")})
        self.values = self.path.evaluate(getattr(self, "start_time", 0.0))

    def step(self, current_time, step_size):
        self.values = self.path.evaluate(current_time + step_size)
