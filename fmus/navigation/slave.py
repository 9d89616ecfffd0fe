"""FMI 2.0 co-simulation slave of the navigation unit: a thin wrapper around model.NavigationModel.

Inputs: x_true .. r_true (the vehicle's eta and nu). Outputs: x .. r, the measured state under the names
the controllers take, so that `vehicle.* -> navigation.*_true` and `navigation.* -> controller.*` insert it.
Parameters: `preset` ("ideal" or "bluerov2"), `seed`, the global `latency`, per group rate_<group> and
latency_<group>, per variable sigma_<v>, bias_<v>, quant_<v>. Their start values are the `ideal` preset's;
at exitInitializationMode every parameter not set through the FMI setter takes the chosen preset's value
(reading a parameter afterwards gives the value in use). Until then the outputs pass the inputs through.
"""
import numpy as np

from ..common.fmi import UnitSlave
from ..common.sname import ETA, ETA_UNITS, NU, NU_UNITS
from .model import DEFAULT_SEED, GROUPS, PRESETS, STATE, UNITS, NavigationConfig, NavigationModel

_GROUP_SENSORS = {"position": "fused DVL/INS dead reckoning", "depth": "pressure sensor",
                  "attitude": "AHRS", "velocity": "DVL", "rates": "gyro"}
_FRAME = {False: "eta, earth-fixed NED", True: "nu, body frame at O'"}


class Navigation(UnitSlave):
    """The navigation sensors between the vehicle and the controller: sampling, delay, noise, bias."""

    description = ("Navigation sensors (position, depth, attitude, DVL velocity, gyro): each group sampled "
                   "at its own rate, delayed, held, with white noise, bias and quantisation per variable; "
                   "presets ideal (exact pass-through) and bluerov2 (docs/navigation.md)")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.model = None
        self.t0 = 0.0
        self.explicit = set()                     # parameters set through the FMI setter
        self.truth = np.zeros(len(STATE))
        for i, name in enumerate(STATE):
            self.inputs([f"{name}_true"], self.truth[i:i + 1],
                        f"true {name} ({_FRAME[name in NU]}), the vehicle's output {name}", UNITS[name])
        self.y = self.truth                       # pass-through until exitInitializationMode
        # after initialisation the measurements are sampled in doStep: the truth set at a communication
        # point reaches them at the next step (in initialisation mode they pass it through)
        truth = lambda name: (f"{name}_true",)            # noqa: E731 (passed through in initialisation)
        self.outputs(ETA, lambda: self.y[:6], f"measured {{name}} ({_FRAME[False]}) as the controller sees it",
                     ETA_UNITS, depends_on=(), initial_depends_on=truth)
        self.outputs(NU, lambda: self.y[6:], f"measured {{name}} ({_FRAME[True]}) as the controller sees it",
                     NU_UNITS, depends_on=(), initial_depends_on=truth)
        ideal = PRESETS["ideal"]
        self._parameter("preset", "ideal", "sensor preset, ideal (exact pass-through) or bluerov2: it gives "
                        "every latency, rate_, sigma_, bias_ and quant_ parameter not set explicitly", kind=str)
        self._parameter("seed", DEFAULT_SEED, "seed of the random streams (one per sensor group)", kind=int,
                        min=0)
        self._parameter("latency", ideal["latency"], "transport delay added to every group (rounded up "
                        "to whole steps with the group's latency)", "s", min=0.0)
        self.parameter("max_extra_latency", 0.0, "the largest extra_latency the delay lines hold", "s", min=0.0)
        self.parameter("extra_latency", 0.0, "transport delay added to every group from the next step on (a "
                       "link that slows down; tunable: an event sets it), at most max_extra_latency", "s",
                       tunable=True, min=0.0)
        for group, names in GROUPS.items():
            sensor = f"the {group} group ({_GROUP_SENSORS[group]}: {' '.join(names)})"
            self._parameter(f"rate_{group}", ideal[f"rate_{group}"],
                            f"sample rate of {sensor}; 0 = every communication step", "Hz", min=0.0)
            self._parameter(f"latency_{group}", ideal[f"latency_{group}"], f"latency of {sensor}", "s",
                            min=0.0)
        for name in STATE:
            unit = UNITS[name]
            self._parameter(f"sigma_{name}", ideal[f"sigma_{name}"],
                            f"standard deviation of the white noise on {name}, per sample", unit, min=0.0)
            self._parameter(f"bias_{name}", ideal[f"bias_{name}"], f"constant bias on {name}", unit)
            self._parameter(f"quant_{name}", ideal[f"quant_{name}"],
                            f"quantisation step of {name} (0 = none)", unit, min=0.0)

    def _parameter(self, name, default, description, unit=None, kind=float, min=None, max=None):
        """A fixed parameter in self.par whose FMI setter records that it was set explicitly."""
        self.par[name] = kind(default)

        def set_value(value):
            self.par[name] = kind(value)
            self.explicit.add(name)

        self.declare(name, "parameter", description, unit, get=lambda: self.par[name], set=set_value,
                     variability="fixed", kind=kind, min=min, max=max)

    def config(self):
        """NavigationConfig of the chosen preset with the explicitly set parameters in place."""
        overrides = {name: self.par[name] for name in self.explicit if name not in ("preset", "seed")}
        return NavigationConfig.from_preset(self.par["preset"], seed=self.par["seed"], **overrides)

    def setup_experiment(self, start_time, stop_time, tolerance):
        self.t0 = float(start_time)

    def exit_initialization_mode(self):
        config = self.config()
        self.par.update(config.values)            # parameters now read as the values in use
        self.model = NavigationModel(config, self.par["max_extra_latency"])
        self.y = self.model.reset(self.t0, self.truth)

    def step(self, current_time, step_size):
        self.model.extra_latency = self.par["extra_latency"]
        self.model.step(current_time + step_size, self.truth)   # inputs: the truth at t + h
