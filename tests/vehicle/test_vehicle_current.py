"""Sea current in the vehicle (Fossen 2011, ch. 10): relative-velocity hydrodynamics, Gauss-Markov, slave.

The current v_c is given in NED; nu_c = [R^T v_c; 0], nu_r = nu - nu_c, and

    M nu_dot = tau + F_c - C_b(nu) nu - [C_a(nu_r) + D_l + D_q(|nu_r|)] nu_r - F_b(eta) + M_a nu_c_dot.
"""
import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository root, for `import fmus`

from fmus.common.kinematics import R_zyx, T_zyx, eta_dot  # noqa: E402
from fmus.vehicle.current import GaussMarkovCurrent, relative_velocity  # noqa: E402
from fmus.vehicle.equations import F_b, rk4  # noqa: E402
from fmus.vehicle.model import VehicleModel  # noqa: E402
from fmus.vehicle.parameters import VehicleParameters  # noqa: E402
from fmus.vehicle.slave import Vehicle  # noqa: E402

ZERO3 = np.zeros(3)


@pytest.fixture(scope="module")
def params():
    return VehicleParameters.from_yaml()


def random_state(rng):
    """A random attitude (|theta| < 1 rad) and a random velocity of about 0.3 m/s, 0.3 rad/s."""
    eta = np.r_[rng.uniform(-5, 5, 3), rng.uniform(-1.0, 1.0, 3)]
    return eta, 0.3 * rng.standard_normal(6)


def body_current(eta, v_c):
    """nu_c = [R(Theta)^T v_c; 0], with the R of kinematics and numpy's matrix product."""
    return np.r_[R_zyx(*eta[3:]).T @ v_c, ZERO3]


# --- zero current: the still-water model, bit for bit ----------------------------------------------

def still_water_step(model, x, h, force):
    """The still-water RK4 macro step of eqs (1)-(2) (equations.rk4), which a zero current must give bit for bit."""
    return rk4(x, force, h, model.n_substeps, model.body)


def _input(k):
    t = 0.05 * k
    return np.array([20 * math.sin(0.7 * t), 5 * math.cos(0.3 * t), 15 * math.sin(1.1 * t + 0.4),
                     0.5 * math.sin(0.9 * t), 1.0 * math.cos(0.5 * t), 0.8 * math.sin(0.4 * t)])


@pytest.mark.parametrize("current", [{}, {"v_c": ZERO3, "v_c_dot": ZERO3}, {"v_c": [0.0, -0.0, 0.0]},
                                     {"v_c_dot": [-0.0, 0.0, 0.0]}], ids=["absent", "zeros", "list", "rate"])
def test_zero_current_is_bit_identical_to_the_still_water_model(params, current):
    """300 macro steps with a varying thrust, an umbilical force and a pick-up half-way: == at every step."""
    model = VehicleModel(params, nu0=[0.1, 0, 0.05, 0, 0, 0.05])
    x = np.r_[model.eta, model.nu]
    F_c = np.array([1.0, -0.5, 0.3, 0.02, -0.01, 0.03])
    for k in range(300):
        if k == 150:
            model.set_payload(1.0)
        tau = _input(k)
        model.step(0.05, tau, F_c, **current)
        x = still_water_step(model, x, 0.05, tau + F_c)
        assert np.array_equal(np.r_[model.eta, model.nu], x), f"differs at step {k}"
    assert np.abs(x[6:]).max() > 0.05, "the run must move the vehicle"


def test_slave_without_current_steps_the_still_water_model(params):
    """The slave with its defaults (V_c = 0, current_sigma = 0) gives the model's still-water steps (==)."""
    slave = _slave()
    model = VehicleModel(params)
    for k in range(100):
        tau = _input(k)
        _set(slave, {f"tau_{d}": value for d, value in zip("XYZKMN", tau)})
        slave.step(0.05 * k, 0.05)
        x = still_water_step(model, np.r_[model.eta, model.nu], 0.05, tau)
        model.eta, model.nu = x[:6], x[6:]
        assert np.array_equal(slave.y[:12], x)         # y = [eta; nu; nu_dot]


# --- the relative-velocity model -----------------------------------------------------------------------

def neutral_damped(params):
    """The vehicle made neutrally buoyant (W = W_w), with linear damping in every degree of freedom.

    The BlueROV2 data have no linear sway, roll and yaw damping (Y_v = K_p = N_r = 0), so a relative
    velocity there decays only as 1/t; with linear damping the approach is exponential and a tight
    tolerance meaningful. Neutral buoyancy removes the steady rise, so the relative velocity goes to 0.
    """
    return dataclasses.replace(params, V=params.m / params.rho,
                               D_l=params.D_l + np.diag([0.0, 15.0, 0.0, 0.5, 0.0, 0.5]))


@pytest.mark.parametrize("v_c", [(0.3, 0.0, 0.0), (0.0, 0.25, 0.0), (0.2, -0.15, 0.0), (0.1, 0.1, 0.05)],
                         ids=["ahead", "beam", "diagonal", "with-vertical"])
def test_unpowered_vehicle_drifts_with_the_current(params, v_c):
    """Zero thrust from rest: the velocity over ground J(eta) nu goes to v_c (NED), nu_r to zero.

    A current from the beam or diagonal makes the vehicle yaw on the way (the Munk moment of u_r v_r);
    the velocity over ground must reach v_c all the same.
    """
    model = VehicleModel(neutral_damped(params))
    for k in range(round(60.0 / 0.05)):
        model.step(0.05, np.zeros(6), v_c=v_c, t=0.05 * k)
    over_ground = eta_dot(model.eta, model.nu)[:3]
    nu_r = model.nu - body_current(model.eta, v_c)
    assert np.abs(over_ground - v_c).max() < 1e-12
    assert np.abs(nu_r).max() < 1e-12
    assert np.allclose(model.eta[:3], 60.0 * np.array(v_c), rtol=0.05, atol=0.05 * np.linalg.norm(v_c))


def test_real_vehicle_sway_approach_follows_the_quadratic_damping_law(params):
    """The real data (no linear sway damping): in a beam current, v_r decays as v_r(t) ~ -m_22 / (d_q t).

    (m + m_a_v) v_r_dot = -d_q v_r |v_r| from v_r(0) = -V gives |v_r(t)| = V / (1 + V d_q t / m_22), about
    m_22 / (d_q t) after 100 s; the vehicle also rises (it is 1 N light), which does not couple into sway
    to first order.
    """
    V, t_end = 0.25, 100.0
    model = VehicleModel(params)
    for _ in range(round(t_end / 0.05)):
        model.step(0.05, np.zeros(6), v_c=(0.0, V, 0.0))
    v_r = (model.nu - body_current(model.eta, (0.0, V, 0.0)))[1]
    m_22, d_q = params.m + params.M_a[1, 1], params.D_q[1, 1, 1]
    expected = V / (1.0 + V * d_q * t_end / m_22)
    assert v_r < 0 and abs(-v_r / expected - 1.0) < 0.1
    assert np.abs(eta_dot(model.eta, model.nu)[:2] - [0.0, V]).max() < 2 * expected


def test_no_hydrodynamic_force_at_zero_relative_velocity(params):
    """nu = nu_c (moving with the water, omega = 0): only the restoring force and the thrust act.

    C_b(nu) nu = 0 without rotation, C_a(0) = D(0) = 0, and nu_c_dot = 0 for a constant current; with a
    changing current the added-mass reaction M_a [R^T v_c_dot; 0] is all that remains of the water.
    """
    rng = np.random.default_rng(11)
    model = VehicleModel(params)
    model.set_payload(1.0)
    p = model.mass_properties
    for _ in range(20):
        eta, _ = random_state(rng)
        v_c, v_c_dot, tau = rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.1, 0.1, 3), rng.standard_normal(6)
        nu = body_current(eta, v_c)
        restoring = -F_b(eta, p.W, p.W_w, p.r_G, p.r_B)
        _, nu_dot = model.derivatives(eta, nu, tau, np.zeros(6), v_c=v_c)
        assert np.allclose(nu_dot, model._M_inv @ (tau + restoring), rtol=0, atol=1e-12)
        _, nu_dot = model.derivatives(eta, nu, tau, np.zeros(6), v_c=v_c, v_c_dot=v_c_dot)
        reaction = params.M_a @ np.r_[R_zyx(*eta[3:]).T @ v_c_dot, ZERO3]
        assert np.allclose(nu_dot, model._M_inv @ (tau + restoring + reaction), rtol=0, atol=1e-12)


def test_galilean_invariance_without_rotation(params):
    """omega = 0, constant current: nu_dot(nu; v_c) = nu_dot(nu - nu_c; still water).

    This holds only without rotation in the formulation used: C_b acts on nu, not on nu_r, and
    nu_c_dot = [-omega x R^T v_c; 0] vanishes only when omega = 0. With omega = 0, C_b(nu) nu =
    C_b(nu_r) nu_r = 0 (every term of C_b nu carries omega), and the added-mass and damping terms see nu_r
    in both cases. (With rotation the two differ by nu_c_dot: see the next test.)
    """
    rng = np.random.default_rng(12)
    model = VehicleModel(params)
    zero = np.zeros(6)
    for _ in range(20):
        eta, nu = random_state(rng)
        nu[3:] = 0.0
        v_c = rng.uniform(-0.5, 0.5, 3)
        _, moving_water = model.derivatives(eta, nu, zero, zero, v_c=v_c)
        _, still_water = model.derivatives(eta, nu - body_current(eta, v_c), zero, zero)
        assert np.allclose(moving_water, still_water, rtol=1e-12, atol=1e-13)


def test_rigid_body_terms_on_relative_velocity_up_to_the_current_acceleration(params):
    """With rotation: nu_dot = nu_dot_still(nu_r) + [-omega x R^T v_c; 0] + M^-1 M_a [R^T v_c_dot; 0].

    For a constant current this is Fossen's Property 10.1 (M_b nu_dot + C_b(nu) nu = M_b nu_r_dot +
    C_b(nu_r) nu_r, so nu_r obeys the still-water equation); a changing current adds the added-mass
    share of its acceleration (the rigid body's share would be the neglected Froude-Krylov force).
    """
    rng = np.random.default_rng(13)
    model = VehicleModel(params)
    model.set_payload(2.25)
    for _ in range(20):
        eta, nu = random_state(rng)
        v_c, v_c_dot, tau = rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.1, 0.1, 3), rng.standard_normal(6)
        R_T = R_zyx(*eta[3:]).T
        nu_r = nu - body_current(eta, v_c)
        _, still = model.derivatives(eta, nu_r, tau, np.zeros(6))
        rotation = np.r_[-np.cross(nu[3:], R_T @ v_c), ZERO3]
        reaction = model._M_inv @ params.M_a @ np.r_[R_T @ v_c_dot, ZERO3]
        for rate, acceleration in ((ZERO3, np.zeros(6)), (v_c_dot, reaction)):
            _, nu_dot = model.derivatives(eta, nu, tau, np.zeros(6), v_c=v_c, v_c_dot=rate)
            assert np.allclose(nu_dot, still + rotation + acceleration, rtol=1e-12, atol=1e-12)


def test_nu_c_dot_is_the_time_derivative_of_the_body_frame_current():
    """nu_c_dot of relative_velocity = d/dt [R(Theta(t))^T v_c(t); 0], central differences along
    Theta_dot = T(Theta) omega and v_c_dot; also nu_r = nu - [R^T v_c; 0] at time s into the step."""
    rng = np.random.default_rng(14)
    eps = 1e-5
    for _ in range(20):
        eta, nu = random_state(rng)
        v_c, v_c_dot, s = rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.1, 0.1, 3), rng.uniform(0, 0.05)
        nu_r, nu_c_dot = relative_velocity(eta, nu, v_c.tolist(), v_c_dot.tolist(), s)
        v_s = v_c + s * v_c_dot
        assert np.allclose(nu_r, nu - body_current(eta, v_s), rtol=0, atol=1e-15)
        attitude_rate = T_zyx(*eta[3:5]) @ nu[3:]
        ahead = R_zyx(*(eta[3:] + eps * attitude_rate)).T @ (v_s + eps * v_c_dot)
        behind = R_zyx(*(eta[3:] - eps * attitude_rate)).T @ (v_s - eps * v_c_dot)
        assert np.allclose(nu_c_dot, np.r_[(ahead - behind) / (2 * eps), ZERO3], rtol=0, atol=1e-9)


def test_rk4_with_a_changing_current_matches_dop853(params):
    """A current linear in time within each step (continuous, its rate changing from step to step):
    RK4 (2 sub-steps) within 1e-6 of DOP853 on the same continuous-time system (4e-7 measured), so every
    stage sees the current at its own time (taking it at the start of the step is off by 3e-2)."""
    h, n = 0.05, 100
    model = VehicleModel(params, nu0=[0.1, 0, 0, 0, 0, 0.2])
    ref = VehicleModel(params)
    x = np.r_[model.eta, model.nu]
    zero = np.zeros(6)
    v_c = np.array([0.2, -0.1, 0.05])
    err = 0.0
    for k in range(n):
        tau = _input(k)
        rate = 0.5 * np.array([math.sin(0.3 * k), math.cos(0.2 * k), 0.3 * math.sin(0.5 * k)])
        model.step(h, tau, v_c=v_c, v_c_dot=rate)
        sol = solve_ivp(lambda t, s, v_c=v_c, rate=rate: np.concatenate(
                            ref.derivatives(s[:6], s[6:], tau, zero, v_c=v_c + t * rate, v_c_dot=rate)),
                        (0, h), x, method="DOP853", rtol=1e-11, atol=1e-13)
        x = sol.y[:, -1]
        v_c = v_c + h * rate
        err = max(err, np.abs(np.r_[model.eta, model.nu] - x).max())
    assert np.abs(x[6:]).max() > 0.05
    assert err < 1e-6


def test_current_input_errors(params):
    model = VehicleModel(params)
    with pytest.raises(ValueError, match="3 NED entries"):
        model.step(0.01, np.zeros(6), v_c=[0.1, 0.2])
    with pytest.raises(ValueError, match="sea current must be finite"):
        model.step(0.01, np.zeros(6), v_c=[0.1, np.nan, 0.0])
    assert np.array_equal(model.nu, np.zeros(6))


# --- the Gauss-Markov part -------------------------------------------------------------------------------

def sequence(gm, h, n):
    return np.array([gm.value] + [gm.advance(h) for _ in range(n)])


def test_gauss_markov_same_seed_same_sequence_different_seed_different():
    a, b, c = (sequence(GaussMarkovCurrent(10.0, 0.1, seed), 0.1, 500) for seed in (3, 3, 4))
    assert np.array_equal(a, b)
    assert np.abs(a - c).min(axis=0).max() > 0 and np.abs(a - c).mean() > 0.01


def test_gauss_markov_is_the_exact_ar1_recursion():
    """v_0 = sigma n_0, v_{k+1} = a v_k + sigma sqrt(1 - a^2) n_{k+1}, a = exp(-h / T), with numpy's
    default generator and the same seed; also for a step that changes and one longer than T."""
    T, sigma, seed = 8.0, 0.07, 21
    gm = GaussMarkovCurrent(T, sigma, seed)
    rng = np.random.default_rng(seed)
    v = sigma * rng.standard_normal(3)
    assert np.array_equal(gm.value, v)
    for h in [0.01] * 50 + [0.3, 2.0, 20.0] * 10:
        a = math.exp(-h / T)
        v = a * v + sigma * math.sqrt(1.0 - a * a) * rng.standard_normal(3)
        assert np.allclose(gm.advance(h), v, rtol=1e-12, atol=1e-16)


@pytest.mark.parametrize("h_over_T", (0.05, 1.0, 3.0))
def test_gauss_markov_stationary_std_and_correlation_time(h_over_T):
    """Over 2 x 10^4 T: std = sigma within 4 %, autocorrelation exp(-lag / T) within 0.03, for steps short
    and long against T (an Euler step would give std sigma sqrt(T / (2 T - h)) and 1 - h / T instead)."""
    T, sigma = 2.0, 0.1
    h = h_over_T * T
    n = round(2e4 * T / h)
    v = sequence(GaussMarkovCurrent(T, sigma, 5), h, n)
    assert abs(v.std(axis=0) / sigma - 1.0).max() < 0.04
    lag = max(1, round(T / h))
    x = v - v.mean(axis=0)
    rho = (x[lag:] * x[:-lag]).mean(axis=0) / x.var(axis=0)
    assert np.abs(rho - math.exp(-lag * h / T)).max() < 0.03


def test_gauss_markov_starts_from_the_stationary_law():
    """v_0 over 3000 seeds has mean 0 and std sigma (the process is stationary from t = 0)."""
    v0 = np.array([GaussMarkovCurrent(5.0, 0.2, seed).value for seed in range(3000)])
    assert np.abs(v0.mean(axis=0)).max() < 4 * 0.2 / math.sqrt(3000)
    assert abs(v0.std(axis=0) / 0.2 - 1.0).max() < 0.05


def test_gauss_markov_parameter_errors():
    for args, message in (((0.0, 0.1, 0), "time constant"), ((5.0, -0.1, 0), "standard deviation"),
                          ((5.0, 0.1, -1), "seed"), ((math.inf, 0.1, 0), "time constant")):
        with pytest.raises(ValueError, match=message):
            GaussMarkovCurrent(*args)
    with pytest.raises(TypeError):
        GaussMarkovCurrent(5.0, 0.1, 1.5)


# --- the slave -----------------------------------------------------------------------------------------

def _slave(**parameters):
    """A Vehicle slave out of initialisation with these parameter values."""
    slave = Vehicle(instance_name="vehicle", resources=None)
    slave.par.update(parameters)
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    return slave


def _set(slave, values):
    """Set Real inputs by name through the FMI setter."""
    vrs = {row["name"]: row["vr"] for row in slave.describe()}
    slave.set_real([vrs[name] for name in values], list(values.values()))


def test_slave_declares_the_current_interface():
    rows = {row["name"]: row for row in Vehicle(instance_name="vehicle", resources=None).describe()}
    for name in ("V_c_N", "V_c_E", "V_c_D"):
        row = rows[name]
        assert (row["causality"], row["unit"], row["start"]) == ("input", "m/s", 0.0)
        assert row["description"].startswith("sea current velocity, NED")
    assert (rows["current_tau"]["unit"], rows["current_tau"]["start"]) == ("s", 60.0)
    assert (rows["current_sigma"]["unit"], rows["current_sigma"]["start"]) == ("m/s", 0.0)
    assert (rows["current_seed"]["type"], rows["current_seed"]["start"]) == ("Integer", 0)
    assert all(rows[name]["causality"] == "parameter"
               for name in ("current_tau", "current_sigma", "current_seed"))
    assert not any("current" in name or name.startswith("V_c") for name, row in rows.items()
                   if row["causality"] == "output")


def test_slave_current_is_the_inputs_plus_the_seeded_gauss_markov_part(params):
    """The slave equals a model stepped with v_c = V_c + v_gm_k, v_c_dot = (v_gm_{k+1} - v_gm_k) / h, the
    Gauss-Markov sequence of the same seed (==); re-initialising replays it, another seed does not."""
    T, sigma, seed, h = 10.0, 0.05, 7, 0.05
    V_c = np.array([0.2, 0.1, 0.0])
    slave = _slave(current_tau=T, current_sigma=sigma, current_seed=seed)

    def run():
        states = []
        for k in range(200):
            _set(slave, {"V_c_N": V_c[0], "V_c_E": V_c[1], "V_c_D": V_c[2], "tau_X": 5.0})
            slave.step(k * h, h)
            states.append(slave.y[:12].copy())
        return np.array(states)

    first = run()
    model, gm = VehicleModel(params), GaussMarkovCurrent(T, sigma, seed)
    for k in range(200):
        v_k = gm.value
        v_next = gm.advance(h)
        model.step(h, [5.0, 0, 0, 0, 0, 0], v_c=V_c + v_k, v_c_dot=(v_next - v_k) / h)
        assert np.array_equal(first[k], np.r_[model.eta, model.nu])
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    assert np.array_equal(run(), first)
    slave.par["current_seed"] = seed + 1
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    assert np.abs(run() - first).max() > 1e-4
