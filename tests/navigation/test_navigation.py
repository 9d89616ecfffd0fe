"""The navigation unit: noise statistics, latency and hold on the step grid, quantisation, the exact
pass-through of `ideal` (alone and in the mission), random streams, presets and overrides, the FMU."""
import math
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository root, for `import fmus`

from cosim.build import build_unit  # noqa: E402
from cosim.runner import run_system  # noqa: E402
from cosim.scenario import UnitSpec, load  # noqa: E402
from cosim.system import build_system  # noqa: E402
from cosim.units import FmuUnit, InProcessUnit  # noqa: E402
from conftest import ROOT  # noqa: E402
from fmus.navigation.model import GROUPS, PRESETS, STATE, NavigationConfig, NavigationModel  # noqa: E402
from fmus.navigation.slave import Navigation  # noqa: E402

H = 0.01
ALL_EVERY_STEP = {f"rate_{g}": 0.0 for g in GROUPS}


def run_model(config, truths, t0=0.0, h=H):
    """Outputs (n + 1, 12) of the model for truths[0] at t0 and truths[k] at t0 + k h."""
    model = NavigationModel(config)
    out = [model.reset(t0, truths[0]).copy()]
    for k in range(1, len(truths)):
        out.append(model.step(t0 + k * h, truths[k]).copy())
    return np.array(out)


def column(name):
    return STATE.index(name)


# -- the measurement model ---------------------------------------------------------------------------

def test_noise_is_white_with_the_given_std_around_truth_plus_bias():
    bias = {f"bias_{n}": 0.01 * (i + 1) * (-1) ** i for i, n in enumerate(STATE)}
    config = NavigationConfig.from_preset("bluerov2", seed=11, quant_z=0.0, **ALL_EVERY_STEP, **bias)
    truth = np.random.default_rng(1).normal(size=len(STATE))
    n = 20000
    samples = run_model(config, np.tile(truth, (n + 1, 1)))[1:]
    for i, name in enumerate(STATE):
        sigma, x = config.values[f"sigma_{name}"], samples[:, i]
        assert abs(x.mean() - truth[i] - bias[f"bias_{name}"]) < 4 * sigma / math.sqrt(n), name
        assert x.std() == pytest.approx(sigma, rel=0.03), name
        e = x - x.mean()
        assert abs(e[1:] @ e[:-1] / (e @ e)) < 4 / math.sqrt(n), name      # lag-1 autocorrelation
    # the variables are independent of one another too
    corr = np.corrcoef(samples.T)
    assert np.max(np.abs(corr - np.eye(len(STATE)))) < 5 / math.sqrt(n)


@pytest.mark.parametrize("latency, latency_depth, depth_steps, other_steps", [
    (0.05, 0.0, 5, 5), (0.0, 0.03, 3, 0), (0.05, 0.03, 8, 5),
    (0.025, 0.0, 3, 3), (0.015, 0.015, 3, 2), (0.07, 0.0, 7, 7), (0.0, 0.0, 0, 0)])
def test_a_step_in_the_truth_appears_latency_over_h_steps_later(latency, latency_depth, depth_steps,
                                                                other_steps):
    """The delay of a group is latency_<group> + latency, rounded up to whole steps (0.07 s / 0.01 s is
    7.000000000000001 in floating point, and 7 steps)."""
    config = NavigationConfig.from_preset("ideal", latency=latency, latency_depth=latency_depth)
    k_step = 20
    truths = np.zeros((60, len(STATE)))
    truths[k_step:] = 1.0
    out = run_model(config, truths)
    for name in STATE:
        delay = depth_steps if name == "z" else other_steps
        expected = np.where(np.arange(60) >= k_step + delay, 1.0, 0.0)
        np.testing.assert_array_equal(out[:, column(name)], expected, err_msg=name)


@pytest.mark.parametrize("rate, steps_per_second", [(10, 100), (30, 100), (400, 100), (11, 1000)])
def test_samples_are_taken_at_the_first_communication_point_at_or_after_k_over_rate(rate, steps_per_second):
    """Truth = the step count: the output names the communication point of the latest sample.

    11 Hz at h = 1 ms puts instant 11 (t = 1 s) at 1000.0000000000001 steps in floating point: on the
    grid it is step 1000.
    """
    config = NavigationConfig.from_preset("ideal", rate_velocity=float(rate))
    n = 2 * steps_per_second                                 # 2 s
    out = run_model(config, np.arange(n + 1.0)[:, None] * np.ones(len(STATE)), h=1.0 / steps_per_second)
    taken = sorted({math.ceil(Fraction(steps_per_second * i, rate)) for i in range(2 * rate + 1)})
    expected = [max(s for s in taken if s <= k) for k in range(n + 1)]
    np.testing.assert_array_equal(out[:, column("u")], expected)
    np.testing.assert_array_equal(out[:, column("x")], np.arange(n + 1.0))     # other groups: every step


def test_noise_is_drawn_once_per_sample_and_held_in_between():
    config = NavigationConfig.from_preset("bluerov2", seed=3)      # DVL and depth at 10 Hz
    out = run_model(config, np.zeros((301, len(STATE))))
    for name in ("x", "z", "u"):
        changes = np.flatnonzero(np.diff(out[:, column(name)])) + 1
        assert set(changes) <= set(range(10, 301, 10)), name                 # only at t = n / 10 s
        # a fresh draw at every sample; z (2 mm noise on a 2 mm grid) repeats its value more often
        assert len(changes) >= (15 if name == "z" else 28), name
    assert np.all(np.diff(out[:, column("phi")]) != 0.0)                     # AHRS: 400 Hz, every step


def test_outputs_are_multiples_of_the_quantisation_step():
    config = NavigationConfig.from_preset("bluerov2", seed=5, quant_psi=0.01, bias_z=0.0007)
    truths = np.random.default_rng(2).normal(size=(200, len(STATE)))
    out = run_model(config, truths)
    for name, q in (("z", 0.002), ("psi", 0.01)):
        ratio = out[:, column(name)] / q
        np.testing.assert_allclose(ratio, np.round(ratio), rtol=0, atol=1e-9)
        error = out[:, column(name)] - truths[:, column(name)] - config.values[f"bias_{name}"]
        assert np.all(np.abs(error[::10]) <= 5 * config.values[f"sigma_{name}"] + q / 2), name
        assert len(np.unique(ratio.round())) >= 15, name          # z: 20 samples at 10 Hz
    assert not np.allclose(out[:, column("x")] / 0.002, np.round(out[:, column("x")] / 0.002))


def test_ideal_passes_the_truth_through_bit_for_bit():
    truths = np.random.default_rng(4).normal(size=(500, len(STATE))) * 10.0 ** np.arange(-6, 6)
    truths[7, :] = -0.0
    truths[9, 3] = 1e-310                                       # a subnormal
    out = run_model(NavigationConfig.from_preset("ideal"), truths)
    np.testing.assert_array_equal(out.view(np.int64), truths.view(np.int64))


def test_the_slave_with_ideal_passes_its_inputs_through_from_initialisation_on():
    slave = Navigation(instance_name="nav", resources=None)
    vr = {row["name"]: row["vr"] for row in slave.describe()}
    inputs, outputs = [vr[f"{n}_true"] for n in STATE], [vr[n] for n in STATE]
    rng = np.random.default_rng(6)
    slave.setup_experiment(0.0, 1.0, None)
    slave.enter_initialization_mode()
    truth = list(rng.normal(size=12))
    slave.set_real(inputs, truth)
    assert slave.get_real(outputs) == truth                     # initialisation mode: pass-through
    slave.exit_initialization_mode()
    for k in range(100):
        truth = list(rng.normal(size=12))
        slave.set_real(inputs, truth)
        assert slave.do_step(k * H, H)
        assert slave.get_real(outputs) == truth


def test_same_seed_same_run_and_one_group_does_not_disturb_another():
    truths = np.zeros((101, len(STATE)))

    def run(seed, **overrides):
        return run_model(NavigationConfig.from_preset("bluerov2", seed=seed, **overrides), truths)

    first = run(7)
    np.testing.assert_array_equal(first, run(7))
    other = run(8)
    assert np.all(np.any(first[1:] != other[1:], axis=0))     # every variable differs
    slower = run(7, rate_position=2.0, sigma_u=0.01)             # position and velocity changed
    untouched = [column(n) for n in GROUPS["depth"] + GROUPS["attitude"] + GROUPS["rates"]]
    np.testing.assert_array_equal(slower[:, untouched], first[:, untouched])
    np.testing.assert_array_equal(slower[:, column("u")], 2.0 * first[:, column("u")])


def test_psi_is_not_wrapped():
    config = NavigationConfig.from_preset("bluerov2", seed=1)
    truths = np.zeros((20, len(STATE)))
    truths[:, column("psi")] = 7.5                             # more than 2 pi: a vehicle that turned
    out = run_model(config, truths)
    assert np.all(np.abs(out[:, column("psi")] - 7.5) < 0.01)


def test_a_changing_step_size_is_refused():
    model = NavigationModel(NavigationConfig.from_preset("ideal"))
    model.reset(0.0, np.zeros(12))
    model.step(0.01, np.zeros(12))
    with pytest.raises(ValueError, match="fixed step"):
        model.step(0.03, np.zeros(12))


def test_an_extra_latency_delays_every_group_from_the_next_step_and_is_bounded_by_its_maximum():
    """A link that slows down: extra_latency 0.05 s from step 30 on, 10 ms steps, ideal sensors: the
    measurement then shows the truth of five steps before (repeating what was shown), and an extra
    latency above max_extra_latency is refused by name."""
    model = NavigationModel(NavigationConfig.from_preset("ideal"), max_extra_latency=0.1)
    model.reset(0.0, np.zeros(12))
    shown = []
    for k in range(1, 61):
        model.extra_latency = 0.05 if k >= 30 else 0.0
        shown.append(model.step(0.01 * k, np.full(12, float(k)))[2])
    assert shown[:29] == [float(k) for k in range(1, 30)]
    assert shown[29:] == [float(k - 5) for k in range(30, 61)]
    model.extra_latency = 0.2
    with pytest.raises(ValueError, match="extra_latency 0.2 s is more than max_extra_latency 0.1 s"):
        model.step(0.61, np.zeros(12))


def test_a_rounding_remainder_step_changes_nothing_and_the_fixed_step_goes_on():
    """OMSimulator's command line sums 0.01 s steps and, its sum 4.99999... below 5, steps once more
    onto 5.0: a step onto the point already reached leaves the measurement as it is; the next whole
    step is still the next point; half a step is a last step cut short (a stop time off the grid): it
    reaches no grid point and changes nothing, and no step is taken after it."""
    config = NavigationConfig.from_preset("bluerov2", seed=1)
    model = NavigationModel(config)
    model.reset(0.0, np.zeros(12))
    t = 0.0
    for _ in range(500):
        t += 0.01
        y = model.step(t, np.full(12, 0.5)).copy()
    assert t != 5.0 and abs(t - 5.0) < 1e-12
    assert np.array_equal(model.step(5.0, np.full(12, 0.9)), y)
    y = model.step(5.01, np.full(12, 0.5)).copy()
    assert np.array_equal(model.step(5.015, np.zeros(12)), y)
    with pytest.raises(ValueError, match="then a last step cut short.*fixed step"):
        model.step(5.02, np.zeros(12))


# -- presets, overrides, parameter checks -----------------------------------------------------------

def initialised(**parameters):
    """A Navigation slave with `parameters` set through its FMI setters, after exitInitializationMode."""
    slave = Navigation(instance_name="nav", resources=None)
    rows = {row["name"]: row for row in slave.describe()}
    slave.setup_experiment(0.0, 1.0, None)
    for name, value in parameters.items():
        setter = {"Real": slave.set_real, "Integer": slave.set_integer, "String": slave.set_string}
        setter[rows[name]["type"]]([rows[name]["vr"]], [value])
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    return slave


def test_start_values_are_the_ideal_preset():
    slave = Navigation(instance_name="nav", resources=None)
    starts = {row["name"]: row["start"] for row in slave.describe() if row["causality"] == "parameter"}
    assert starts.pop("preset") == "ideal" and starts.pop("seed") == 0
    assert starts.pop("max_extra_latency") == starts.pop("extra_latency") == 0.0   # the link's, not a sensor's
    assert starts == PRESETS["ideal"]


def test_preset_gives_every_parameter_not_set_explicitly():
    slave = initialised(preset="bluerov2", sigma_x=0.0, rate_velocity=5.0, latency=0.04)
    par = slave.par
    assert par["sigma_x"] == 0.0                   # explicit, although equal to its start value
    assert par["rate_velocity"] == 5.0 and par["latency"] == 0.04
    assert par["sigma_y"] == 0.005 and par["quant_z"] == 0.002 and par["rate_depth"] == 10.0
    assert {k: v for k, v in par.items() if k not in ("preset", "seed", "sigma_x", "rate_velocity",
                                                       "latency", "max_extra_latency", "extra_latency")} == \
        {k: v for k, v in PRESETS["bluerov2"].items() if k not in ("sigma_x", "rate_velocity", "latency")}
    ideal = initialised(sigma_u=0.02)
    assert ideal.par["sigma_u"] == 0.02 and ideal.par["sigma_v"] == 0.0 and ideal.par["rate_velocity"] == 0.0


def test_bluerov2_preset_holds_the_documented_values():
    p = PRESETS["bluerov2"]
    assert [p[f"rate_{g}"] for g in GROUPS] == [10.0, 10.0, 400.0, 10.0, 400.0]
    assert all(p[f"latency_{g}"] == 0.0 for g in GROUPS) and p["latency"] == 0.0
    assert [p[f"sigma_{n}"] for n in STATE] == pytest.approx(
        [0.005, 0.005, 0.002] + list(np.radians([0.05, 0.05, 0.1])) + [0.005] * 3 + [0.005] * 3, rel=1e-15)
    assert all(p[f"bias_{n}"] == 0.0 for n in STATE)
    assert {n: p[f"quant_{n}"] for n in STATE if p[f"quant_{n}"]} == {"z": 0.002}


@pytest.mark.parametrize("name, value, message", [
    ("rate_velocity", -1.0, r"rate_velocity = -1 Hz is negative: give a sample rate >= 0 Hz"),
    ("latency", -0.01, r"latency = -0.01 s is negative: give a delay >= 0 s"),
    ("latency_depth", -0.5, r"latency_depth = -0.5 s is negative"),
    ("sigma_psi", -0.1, r"sigma_psi = -0.1 rad is negative: give a standard deviation >= 0 rad"),
    ("quant_z", -0.002, r"quant_z = -0.002 m is negative: give a quantisation step >= 0 m"),
    ("sigma_u", math.nan, r"sigma_u = nan is not a finite number"),
    ("bias_q", math.inf, r"bias_q = inf is not a finite number"),
    ("seed", -3, r"seed = -3: give an integer >= 0"),
    ("preset", "bluerov", r"unknown preset 'bluerov': the presets are 'ideal', 'bluerov2'"),
])
def test_bad_parameters_are_refused_at_exit_of_initialisation(name, value, message):
    with pytest.raises(ValueError, match=message):
        initialised(**{name: value})


def test_a_negative_bias_is_a_bias():
    assert initialised(bias_x=-0.2).model.reset(0.0, np.zeros(12))[0] == -0.2


# -- in the master and as an FMU --------------------------------------------------------------------

def short_mission(tmp_path, name, navigation=None):
    """sampling_1kg, 3 s, in-process; with `navigation` (its parameters) right after the vehicle."""
    scenario = load(ROOT / "scenarios" / "sampling_1kg.yaml")
    spec = scenario.spec
    spec.stop = 3.0
    spec.events = []                              # the pick-up is at 71 s
    if navigation is not None:
        spec.units["navigation"] = UnitSpec(builtin="navigation", parameters=navigation)
        spec.connections.remove("vehicle.* -> controller.*")
        spec.connections += ["vehicle.* -> navigation.*_true", "navigation.* -> controller.*"]
        order = spec.algorithm.order
        order.insert(order.index("vehicle") + 1, "navigation")
    system = build_system(scenario, mode="in-process")
    if navigation is not None:
        into = [(c.src_var.name, c.dst_var.name) for c in system.connections if c.dst == "navigation"]
        assert into == [(n, f"{n}_true") for n in STATE]        # the wildcard `vehicle.* -> navigation.*_true`
        assert sorted(c.dst_var.name for c in system.connections
                      if c.src == "navigation") == sorted(STATE)
    result = run_system(system, tmp_path / f"{name}.csv")
    assert result.complete, result.error
    return result


def test_ideal_navigation_after_the_vehicle_leaves_the_mission_bit_identical(tmp_path):
    direct = short_mission(tmp_path, "direct")
    ideal = short_mission(tmp_path, "ideal", {})
    assert ideal.columns == direct.columns
    assert any(c.startswith("vehicle.") for c in direct.columns)
    assert any(c.startswith("controller.") for c in direct.columns)
    rows = np.array(direct.rows)
    np.testing.assert_array_equal(np.array(ideal.rows), rows)
    assert np.ptp(rows[:, direct.columns.index("controller.tau_d_Z")]) > 0   # the loop did something
    noisy = short_mission(tmp_path, "noisy", {"preset": "bluerov2", "seed": 1})
    tau = direct.columns.index("controller.tau_d_X")
    assert not np.array_equal(np.array(noisy.rows)[:, tau], rows[:, tau])   # the unit is in the loop


def test_fmu_in_fmpy_gives_the_in_process_outputs(fmu_dir):
    """bluerov2 with a seed and a latency: a String, an Integer and Reals set through both adapters."""
    fmu = FmuUnit("nav_fmu", build_unit("navigation", fmu_dir).path)
    local = InProcessUnit("nav_local", Navigation)
    variables = fmu.variables
    assert {n: (v.type, v.causality, v.physical_unit) for n, v in variables.items()} == \
        {n: (v.type, v.causality, v.physical_unit) for n, v in local.variables.items()}
    inputs = [variables[f"{n}_true"].vr for n in STATE]
    outputs = [variables[n].vr for n in STATE]
    used = [variables[n].vr for n in ("rate_velocity", "quant_z", "latency", "sigma_psi")]
    rng = np.random.default_rng(9)
    truths = rng.normal(size=(151, len(STATE)))
    results = []
    for unit in (fmu, local):
        unit.setup(0.0, 1.5)
        unit.set_values([variables["preset"].vr], ["bluerov2"], "String")
        unit.set_values([variables["seed"].vr], [42], "Integer")
        unit.set_values([variables["latency"].vr], [0.03])
        unit.enter_initialization()
        unit.set_values(inputs, list(truths[0]))
        unit.exit_initialization()
        assert unit.get_real(used) == [10.0, 0.002, 0.03, math.radians(0.1)]   # the preset arrived
        out = [unit.get_real(outputs)]
        for k in range(1, len(truths)):
            unit.set_values(inputs, list(truths[k]))
            unit.do_step((k - 1) * H, H)
            out.append(unit.get_real(outputs))
        unit.terminate()
        results.append(np.array(out))
    np.testing.assert_array_equal(results[0], results[1])
    assert np.all(results[0] != truths)
