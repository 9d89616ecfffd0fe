"""Navigation sensors: what the controller sees of the vehicle's true state [eta; nu].

One sensor per group of state variables (GROUPS). On the communication-step grid from the start time t0,
a sensor takes its samples at the instants t0 + n / rate (each at the first communication point at or
after the instant; rate 0: at every communication point), and a sample taken at t_s is output from the
first communication point at or after t_s + latency_<group> + latency, held until the next one is
(zero-order hold). A sample is quantise(truth + bias + noise): noise ~ N(0, sigma^2) drawn once per
sample from the group's own random stream (SeedSequence(seed).spawn), quantise(v) = q round(v / q) for
q > 0. Variables without noise, bias and quantisation pass through bit for bit; psi is not wrapped.
docs/navigation.md states the timing; the `bluerov2` preset's numbers are in bluerov2_sensors.yaml.
"""
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..common.clock import TOLERANCE, StepClock, whole_steps
from ..common.data_files import load_plain, own_file
from ..common.indexing import index_of
from ..common.sname import ETA, ETA_UNITS, NU, NU_UNITS

STATE = ETA + NU
UNITS = dict(zip(STATE, ETA_UNITS + NU_UNITS))
GROUPS = {
    "position": ("x", "y"),               # DVL/INS dead reckoning
    "depth": ("z",),                      # pressure sensor
    "attitude": ("phi", "theta", "psi"),  # AHRS
    "velocity": ("u", "v", "w"),          # DVL bottom track, body frame
    "rates": ("p", "q", "r"),             # gyro, body frame
}
PARAMETERS = (("latency",) + tuple(f"{kind}_{g}" for g in GROUPS for kind in ("rate", "latency"))
              + tuple(f"{kind}_{v}" for v in STATE for kind in ("sigma", "bias", "quant")))
DEFAULT_SEED = 0
PRESET_FILE = own_file(Path(__file__).with_name("bluerov2_sensors.yaml"))   # JSON inside an FMU


def load_preset(path=PRESET_FILE):
    """The parameter values (name -> value, PARAMETERS) of a file in the layout of bluerov2_sensors.yaml."""
    data = load_plain(path)
    try:
        values = {"latency": data["latency"]}
        for group in GROUPS:
            values[f"rate_{group}"] = data["groups"][group]["rate"]
            values[f"latency_{group}"] = data["groups"][group]["latency"]
        for name in STATE:
            for kind in ("sigma", "bias", "quant"):
                values[f"{kind}_{name}"] = data["variables"][name][kind]
    except (KeyError, TypeError) as exc:
        raise ValueError(f"{path}: missing entry {exc}") from None
    return {name: float(value) for name, value in values.items()}


# Read once, when the module is imported: the host may delete an FMU's unzip folder while the module
# lives on (fmpy's simulate_fmu does), and every instance of the FMU shares this module.
PRESETS = {"ideal": dict.fromkeys(PARAMETERS, 0.0), "bluerov2": load_preset()}


def _check(name, value, unit, what):
    if not math.isfinite(value):
        raise ValueError(f"{name} = {value} is not a finite number: give {what}")
    if value < 0 and not name.startswith("bias_"):
        raise ValueError(f"{name} = {value:g} {unit} is negative: give {what}")


@dataclass(frozen=True)
class NavigationConfig:
    """Every sensor parameter by its FMI name (PARAMETERS, SI units) and the seed of the random streams."""

    values: dict
    seed: int = DEFAULT_SEED

    def __post_init__(self):
        unknown = sorted(set(self.values) - set(PARAMETERS))
        missing = [name for name in PARAMETERS if name not in self.values]
        if unknown or missing:
            raise ValueError(f"navigation parameters: unknown {unknown}, missing {missing}")
        for group in GROUPS:
            _check(f"rate_{group}", self.values[f"rate_{group}"], "Hz",
                   "a sample rate >= 0 Hz (0: a sample at every communication step)")
            _check(f"latency_{group}", self.values[f"latency_{group}"], "s", "a delay >= 0 s")
        _check("latency", self.values["latency"], "s", "a delay >= 0 s")
        for name in STATE:
            _check(f"sigma_{name}", self.values[f"sigma_{name}"], UNITS[name],
                   f"a standard deviation >= 0 {UNITS[name]}")
            _check(f"bias_{name}", self.values[f"bias_{name}"], UNITS[name], f"a bias in {UNITS[name]}")
            _check(f"quant_{name}", self.values[f"quant_{name}"], UNITS[name],
                   f"a quantisation step >= 0 {UNITS[name]} (0: none)")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed = {self.seed!r}: give an integer >= 0")

    @classmethod
    def from_preset(cls, name, seed=DEFAULT_SEED, **overrides):
        """The preset `name` ('ideal' or 'bluerov2') with the parameters in `overrides` replaced."""
        if name not in PRESETS:
            raise ValueError(f"unknown preset {name!r}: the presets are "
                             + ", ".join(repr(p) for p in PRESETS))
        unknown = sorted(set(overrides) - set(PARAMETERS))
        if unknown:
            raise ValueError(f"unknown navigation parameter(s) {unknown}: the parameters are "
                             f"{', '.join(PARAMETERS)}")
        return cls({**PRESETS[name], **{k: float(v) for k, v in overrides.items()}}, seed)


class _Sensor:
    """One physical sensor: a slice of the state sampled, delayed in a ring buffer and held."""

    def __init__(self, config, group):
        names = GROUPS[group]
        values = config.values
        self.index = slice(STATE.index(names[0]), STATE.index(names[-1]) + 1)
        self.rate = values[f"rate_{group}"]
        self.latency = values[f"latency_{group}"] + values["latency"]
        sigma = np.array([values[f"sigma_{n}"] for n in names])
        quant = np.array([values[f"quant_{n}"] for n in names])
        self.bias = np.array([values[f"bias_{n}"] for n in names])
        self.biased = bool(np.any(self.bias))
        self.noisy = index_of(np.flatnonzero(sigma))      # only these variables are changed by noise
        self.sigma = sigma[self.noisy]
        self.quantised = index_of(np.flatnonzero(quant))
        self.quant = quant[self.quantised]
        self.held = np.zeros(len(names))       # the latest sample
        self._normal = np.zeros(len(names))
        self.rng = None
        self.h = None                          # the grid, from the first step
        self.delay = 0                         # whole steps from taking a sample to showing it
        self.ring = None                       # the samples of the last delay + 1 communication points
        self._n = 0                            # index of the latest sample instant due
        self._next = 0                         # communication point of the next sample

    def _sample(self, truth):
        m = self.held
        m[:] = truth[self.index]
        if self.biased:
            m += self.bias
        if self.sigma.size:
            self.rng.standard_normal(out=self._normal)
            m[self.noisy] += self.sigma * self._normal[self.noisy]
        if self.quant.size:
            m[self.quantised] = self.quant * np.round(m[self.quantised] / self.quant)

    def reset(self, rng, truth, out):
        """The sample of instant n = 0, taken at t0; it is output until a later sample shows."""
        self.rng = rng
        self._sample(truth)
        out[self.index] = self.held

    def start(self, h, extra_steps=0):
        """Lay the sensor on the step grid of size h: the delay line, long enough for up to extra_steps
        more of delay, is filled with the t0 sample."""
        self.h = h
        self.delay = whole_steps(self.latency, h)
        self.ring = np.tile(self.held, (self.delay + extra_steps + 1, 1))
        self._n = 0
        self._next = self._step_of(1)

    def _step_of(self, n):
        """The communication point (step count from t0) at which the sample of instant n is taken."""
        return n if self.rate == 0 else whole_steps(n, self.rate * self.h)   # instant n / rate, in steps of h

    def advance(self, k, truth, out, extra=0):
        """Communication point k: sample if an instant fell due, write the output visible at k, `extra`
        steps later than the sensor's own delay (at most the extra steps of `start`)."""
        if k >= self._next:
            self._sample(truth)
            while self._next <= k:            # several instants within one step give one sample
                self._n += 1
                self._next = self._step_of(self._n)
        length = len(self.ring)
        if length > 1:
            self.ring[k % length] = self.held
            out[self.index] = self.ring[(k - self.delay - extra) % length]
        else:
            out[self.index] = self.held


class NavigationModel:
    """The five sensors of GROUPS on a fixed communication step; `y` is the measured state (12,).

    `reset(t0, truth)` takes the first samples; `step(t_end, truth)` advances to the communication point
    t_end with `truth` the true state at t_end, taken on the grid of the first step (common/clock.py):
    the step size must stay the same, a step onto the point already reached (a host's rounding
    remainder, e.g. OMSimulator summing its steps) or a last step cut short changes nothing. `extra_latency` (s, at most
    `max_extra_latency`) delays every group further from the next step on: a link that slows down.
    """

    def __init__(self, config, max_extra_latency=0.0):
        self.config = config
        self.max_extra_latency = float(max_extra_latency)
        self.extra_latency = 0.0
        self.sensors = [_Sensor(config, group) for group in GROUPS]
        self.y = np.zeros(len(STATE))
        self._clock = None

    def reset(self, t0, truth):
        truth = np.asarray(truth, dtype=float)
        streams = np.random.SeedSequence(self.config.seed).spawn(len(self.sensors))
        for sensor, stream in zip(self.sensors, streams):
            sensor.reset(np.random.default_rng(stream), truth, self.y)
        self._clock = StepClock(t0)
        return self.y

    def step(self, t_end, truth):
        clock = self._clock
        if clock is None:
            raise RuntimeError("NavigationModel.step before reset")
        first = clock.h is None
        if not clock.reach(t_end) or clock.cut:
            return self.y      # onto the point already reached, or a last step cut short: no grid point, no sample
        k, h = clock.k, clock.h
        if first:
            self._max_extra = whole_steps(self.max_extra_latency, h)
            for sensor in self.sensors:
                sensor.start(h, self._max_extra)
        if self.extra_latency > self.max_extra_latency * (1 + TOLERANCE):
            raise ValueError(f"extra_latency {self.extra_latency:g} s is more than max_extra_latency "
                             f"{self.max_extra_latency:g} s: give max_extra_latency at least as large")
        extra = whole_steps(self.extra_latency, h)
        truth = np.asarray(truth, dtype=float)
        for sensor in self.sensors:
            sensor.advance(k, truth, self.y, min(extra, self._max_extra))
        return self.y
