"""Physics tests of the vehicle model (eqs 1-12). Every vehicle number comes from bluerov2_heavy.yaml.

Frames: body FRD at O', earth NED (z down). Pitch theta > 0 raises the bow, so bow down is theta < 0.
"""
import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from ruamel.yaml import YAML
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository root, for `import fmus`

from fmus.common.kinematics import R_zyx  # noqa: E402
from fmus.vehicle.equations import C_a, C_b, D_q, F_b, M_b  # noqa: E402
from fmus.vehicle.model import VehicleModel, VehicleStateError  # noqa: E402
from fmus.vehicle.parameters import DEFAULT_DATA, VehicleParameters, with_payload  # noqa: E402

PAYLOADS = (1.0, 2.25)   # kg, the case-study objects (paper, section 4)
H = 0.01                 # s, macro step used by most tests


@pytest.fixture(scope="module")
def params():
    return VehicleParameters.from_yaml()


@pytest.fixture(scope="module")
def raw():
    return YAML(typ="safe").load(DEFAULT_DATA.read_text())


def conservative(params):
    """The vehicle without damping and without restoring forces (g = 0)."""
    zero6 = np.zeros((6, 6))
    return dataclasses.replace(params, D_l=zero6, D_q=np.zeros((6, 6, 6)), g=0.0)


def random_nu(rng, scale=0.5):
    return scale * rng.standard_normal(6)


def run(model, t_end, tau, h=H):
    """Step a model for t_end seconds with a constant input; return the list of (eta, nu) after each step."""
    out = []
    for k in range(round(t_end / h)):
        model.step(h, tau, t=k * h)
        out.append((model.eta, model.nu))
    return out


# --- data file and matrices ---------------------------------------------------------------------------

def test_loader_builds_positive_matrices_from_fossen_derivatives(params, raw):
    from fmus.vehicle.parts import lumped_of
    body = lumped_of(DEFAULT_DATA)          # the file's parts, lumped (tests/vehicle/test_parts.py)
    assert params.m == body.m and params.V == body.V
    assert np.array_equal(params.I_O, body.I_O) and np.array_equal(params.r_G, body.r_G)
    assert np.array_equal(np.diag(params.M_a), [-v for v in raw["added_mass"].values()])
    assert np.array_equal(np.diag(params.D_l), [-v for v in raw["linear_damping"].values()])
    for i, v in enumerate(raw["quadratic_damping"].values()):
        expected = np.zeros((6, 6))
        expected[i, i] = -v
        assert np.array_equal(params.D_q[i], expected)
    assert np.all(np.diag(params.M_a) > 0) and np.all(np.diag(params.D_l) >= 0)


def test_loader_accepts_full_matrices(tmp_path, raw):
    rng = np.random.default_rng(1)
    A = rng.standard_normal((6, 6))
    M_a = A @ A.T + 6 * np.eye(6)
    D_l = rng.standard_normal((6, 6))
    D_qs = rng.standard_normal((6, 6, 6))
    data = dict(raw, added_mass={"matrix": M_a.tolist()}, linear_damping={"matrix": D_l.tolist()},
                quadratic_damping={"matrices": D_qs.tolist()})
    path = tmp_path / "full.yaml"
    with path.open("w") as f:
        YAML(typ="safe").dump(data, f)
    p = VehicleParameters.from_yaml(path)
    assert np.array_equal(p.M_a, M_a) and np.array_equal(p.D_l, D_l) and np.array_equal(p.D_q, D_qs)

    for broken, message in (({"matrix": M_a.tolist(), "X_udot": -1.0}, "'added_mass' must hold exactly"),
                            ({"matrix": M_a[:5].tolist()}, r"M_a must have shape \(6, 6\)"),
                            (None, "missing entry 'added_mass'")):
        if broken is None:
            del data["added_mass"]
        else:
            data["added_mass"] = broken
        with path.open("w") as f:
            YAML(typ="safe").dump(data, f)
        with pytest.raises(ValueError, match=message):
            VehicleParameters.from_yaml(path)


@pytest.mark.parametrize("dm", (0.0,) + PAYLOADS)
def test_mass_matrix_symmetric_positive_definite(params, dm):
    M = VehicleModel(params).M if dm == 0 else _model_with_payload(params, dm).M
    assert np.array_equal(M, M.T)
    assert np.linalg.eigvalsh(M).min() > 0


def _model_with_payload(params, dm, **kw):
    model = VehicleModel(params, **kw)
    model.set_payload(dm)
    return model


def test_M_b_gives_the_rigid_body_momentum(params):
    """M_b nu = [m (v + w x r_G); I_O w + m r_G x v] (linear and angular momentum about O')."""
    nu = random_nu(np.random.default_rng(2))
    v, w = nu[:3], nu[3:]
    momentum = np.r_[params.m * (v + np.cross(w, params.r_G)), params.I_O @ w + params.m * np.cross(params.r_G, v)]
    assert np.allclose(M_b(params.m, params.r_G, params.I_O) @ nu, momentum, rtol=0, atol=1e-14)


@pytest.mark.parametrize("dm", (0.0,) + PAYLOADS)
def test_coriolis_matrices_do_no_work(params, dm):
    """nu^T C_b(nu) nu = 0 and nu^T C_a(nu) nu = 0 (and both matrices are skew-symmetric)."""
    p = with_payload(params, dm)
    rng = np.random.default_rng(3)
    for _ in range(20):
        nu = random_nu(rng)
        for C in (C_b(nu, p.m, p.r_G, p.I_O), C_a(nu, params.M_a)):
            assert np.array_equal(C, -C.T)
            assert abs(nu @ C @ nu) < 1e-13


@pytest.mark.parametrize("dm", (0.0,) + PAYLOADS)
def test_C_b_matches_newton_euler(params, dm):
    """C_b(nu) nu = [m (w x v + w x (w x r_G)); m r_G x (w x v) + w x (I_O w)]."""
    p = with_payload(params, dm)
    rng = np.random.default_rng(4)
    for _ in range(20):
        nu = random_nu(rng)
        v, w = nu[:3], nu[3:]
        expected = np.r_[p.m * (np.cross(w, v) + np.cross(w, np.cross(w, p.r_G))),
                         p.m * np.cross(p.r_G, np.cross(w, v)) + np.cross(w, p.I_O @ w)]
        assert np.allclose(C_b(nu, p.m, p.r_G, p.I_O) @ nu, expected, rtol=0, atol=1e-13)


def test_C_a_matches_kirchhoff(params):
    """C_a(nu) nu = [w x a1; v x a1 + w x a2], a = M_a nu (also for a full symmetric M_a)."""
    rng = np.random.default_rng(5)
    A = rng.standard_normal((6, 6))
    for M_a in (params.M_a, A @ A.T):
        for _ in range(20):
            nu = random_nu(rng)
            v, w = nu[:3], nu[3:]
            a = M_a @ nu
            expected = np.r_[np.cross(w, a[:3]), np.cross(v, a[:3]) + np.cross(w, a[3:])]
            assert np.allclose(C_a(nu, M_a) @ nu, expected, rtol=0, atol=1e-13)


def test_D_q_rows_are_quadratic_forms():
    """(D_q(|nu|) nu)_i = |nu|^T D_q_i nu, eq (11), for a full D_q."""
    rng = np.random.default_rng(6)
    D_qs = rng.standard_normal((6, 6, 6))
    nu = random_nu(rng)
    expected = [np.abs(nu) @ D_qs[i] @ nu for i in range(6)]
    assert np.allclose(D_q(np.abs(nu), D_qs) @ nu, expected, rtol=0, atol=1e-13)


@pytest.mark.parametrize("dm", (0.0,) + PAYLOADS)
def test_F_b_is_minus_the_gravity_and_buoyancy_wrench(params, dm):
    """F_b(eta) of eq (12) = -[f_g + f_B; r_G x f_g + r_B x f_B], the NED forces rotated into the body."""
    p = with_payload(params, dm)
    rng = np.random.default_rng(7)
    for _ in range(20):
        eta = rng.uniform(-1.2, 1.2, 6)
        R = R_zyx(*eta[3:])
        f_g, f_B = R.T @ [0, 0, p.W], R.T @ [0, 0, -p.W_w]
        wrench = np.r_[f_g + f_B, np.cross(p.r_G, f_g) + np.cross(p.r_B, f_B)]
        assert np.allclose(F_b(eta, p.W, p.W_w, p.r_G, p.r_B), -wrench, rtol=0, atol=1e-12)


# --- payload ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("dm", PAYLOADS)
def test_set_payload_updates_mass_properties(params, dm):
    model = VehicleModel(params)
    M_inv_before = model._M_inv
    model.set_payload(dm)
    m = params.m + dm
    r_G = (params.m * params.r_G + dm * params.r_p) / m
    S_p = np.array([[0, -params.r_p[2], params.r_p[1]], [params.r_p[2], 0, -params.r_p[0]],
                    [-params.r_p[1], params.r_p[0], 0]])
    I_O = params.I_O - dm * S_p @ S_p
    V_p = dm / params.rho_p
    r_B = (params.V * params.r_B + V_p * params.r_p) / (params.V + V_p)
    p = model.mass_properties
    assert model.payload_mass == dm
    assert np.isclose(p.m, m, rtol=1e-15) and np.isclose(p.W, m * params.g, rtol=1e-15)
    assert np.isclose(p.W_w, params.rho * params.g * (params.V + V_p), rtol=1e-15)
    assert np.allclose(p.r_G, r_G, rtol=1e-14, atol=0) and np.allclose(p.r_B, r_B, rtol=1e-14, atol=0)
    assert np.allclose(p.I_O, I_O, rtol=1e-14, atol=0)
    assert np.allclose(model.M, M_b(m, r_G, I_O) + params.M_a, rtol=1e-14, atol=1e-15)
    assert np.allclose(model._M_inv @ model.M, np.eye(6), rtol=0, atol=1e-12)
    assert model._M_inv is not M_inv_before

    cached = model._M_inv
    model.set_payload(dm)
    assert model._M_inv is cached, "an unchanged payload must not recompute M^-1"
    model.set_payload(0.0)
    assert np.array_equal(model.M, VehicleModel(params).M)
    with pytest.raises(ValueError, match="payload mass"):
        model.set_payload(-dm)


# --- dynamics -----------------------------------------------------------------------------------------

def test_kinetic_energy_conserved_without_damping_and_restoring(params):
    """20 s of free motion (payload held) from a random nu of about 0.3 m/s, 0.3 rad/s, h = 0.01 s with
    2 sub-steps: 0.5 nu^T M nu stays constant to relative 1e-8 (the RK4 drift is about 4e-10).

    With g = 0 the attitude does not enter the nu-equations; it is reset before each step because the
    free body tumbles (Munk moment) and would reach the Euler-angle limit, which is not what is tested.
    """
    model = _model_with_payload(conservative(params), PAYLOADS[-1], nu0=random_nu(np.random.default_rng(8), 0.3))
    E0 = model.kinetic_energy(model.nu)
    energies = []
    for _ in range(round(20.0 / H)):
        model.eta = np.zeros(6)
        model.step(H, np.zeros(6))
        energies.append(model.kinetic_energy(model.nu))
    assert np.max(np.abs(np.array(energies) / E0 - 1.0)) < 1e-8
    assert np.abs(model.nu[3:]).max() > 0.05, "the body must keep rotating"


def test_kinetic_energy_never_increases_with_damping(params):
    p = dataclasses.replace(params, g=0.0)
    model = VehicleModel(p, nu0=random_nu(np.random.default_rng(9)))
    E0 = model.kinetic_energy(model.nu)
    energies = [E0] + [model.kinetic_energy(nu) for _, nu in run(model, 10.0, np.zeros(6), h=0.02)]
    assert np.all(np.diff(energies) <= 0.0)
    assert energies[-1] < 1e-3 * energies[0]


def test_constant_heave_force_reaches_terminal_velocity(params):
    """Z = d_l w + d_q w|w| (restoring removed with g = 0), for both directions of the force."""
    p = dataclasses.replace(params, g=0.0)
    d_l, d_q = p.D_l[2, 2], p.D_q[2, 2, 2]
    for Z in (20.0, -20.0):
        w = math.copysign((-d_l + math.sqrt(d_l ** 2 + 4 * d_q * abs(Z))) / (2 * d_q), Z)
        model = VehicleModel(p)
        run(model, 20.0, [0, 0, Z, 0, 0, 0], h=0.05)
        assert np.isclose(model.nu[2], w, rtol=1e-9, atol=0)
        assert np.allclose(np.delete(model.nu, 2), 0.0, rtol=0, atol=1e-9)


def test_longitudinal_force_keeps_symmetric_vehicle_in_its_plane(params):
    """Surge force on the port/starboard-symmetric vehicle: no sway, roll, yaw (v, p, r, y, phi, psi)."""
    assert params.r_G[1] == params.r_B[1] == params.r_p[1] == 0.0
    for dm in (0.0, PAYLOADS[0]):
        model = _model_with_payload(params, dm)
        states = run(model, 20.0, [30.0, 0, 0, 0, 0, 0], h=0.05)
        lateral = np.array([[eta[1], eta[3], eta[5], nu[1], nu[3], nu[5]] for eta, nu in states])
        assert np.abs(lateral).max() < 1e-12
        assert model.nu[0] > 0.1 and model.eta[0] > 1.0


def test_positively_buoyant_vehicle_rises_heavy_one_sinks(params):
    light = with_payload(params, 0.0)
    heavy = with_payload(params, PAYLOADS[0])
    assert light.W_w > light.W and heavy.W > heavy.W_w, "the data no longer give the tested buoyancies"
    model = VehicleModel(params)
    run(model, 10.0, np.zeros(6), h=0.05)
    assert model.eta[2] < -0.1 and model.nu[2] < 0
    model = _model_with_payload(params, PAYLOADS[0])
    run(model, 10.0, np.zeros(6), h=0.05)
    assert model.eta[2] > 0.5 and model.nu[2] > 0


def test_forward_payload_pitches_bow_down_to_static_equilibrium(params):
    """A payload at r_p (x_p > 0) pitches the bow down: theta < 0 (FRD/NED: theta > 0 is bow up).

    The payload density is chosen so that weight equals buoyancy after the pick-up; the vehicle then settles
    where the pitch moment of eq (12) vanishes: tan(theta) = -(W x_G - W_w x_B) / (W z_G - W_w z_B).
    """
    assert params.r_p[0] > 0
    dm = PAYLOADS[0]
    bare = with_payload(params, 0.0)
    rho_p = params.rho / (1.0 - (bare.W_w - bare.W) / (dm * params.g))
    p = dataclasses.replace(params, rho_p=rho_p)
    props = with_payload(p, dm)
    assert np.isclose(props.W, props.W_w, rtol=1e-14)
    theta_eq = math.atan2(-(props.W * props.r_G[0] - props.W_w * props.r_B[0]),
                          props.W * props.r_G[2] - props.W_w * props.r_B[2])
    model = _model_with_payload(p, dm)
    run(model, 40.0, np.zeros(6), h=0.05)
    theta = model.eta[4]
    assert theta < math.radians(-3)
    assert (R_zyx(*model.eta[3:]) @ [1, 0, 0])[2] > 0, "the bow must point down (+z in NED)"
    assert abs(theta - theta_eq) < 1e-6
    assert np.abs(model.nu).max() < 1e-6

    model = _model_with_payload(params, dm)   # the default, dense payload: sinks bow down
    run(model, 20.0, np.zeros(6), h=0.05)
    assert model.eta[4] < math.radians(-1) and model.nu[2] > 0


# --- integrator ---------------------------------------------------------------------------------------

def _input(k):
    """A step-wise constant, time-varying generalized force for macro step k."""
    t = 0.05 * k
    return np.array([20 * math.sin(0.7 * t), 5 * math.cos(0.3 * t), 15 * math.sin(1.1 * t + 0.4),
                     0.5 * math.sin(0.9 * t), 1.0 * math.cos(0.5 * t), 0.8 * math.sin(0.4 * t)])


def test_rk4_matches_dop853_with_zero_order_hold(params):
    """10 s with a piecewise constant input and a payload step at 5 s: RK4 within 1e-6 of DOP853."""
    h, n = 0.05, 200
    model = VehicleModel(params, nu0=[0.1, 0, 0, 0, 0, 0.05])
    ref = VehicleModel(params)
    x = np.r_[model.eta, model.nu]
    zero = np.zeros(6)
    err = 0.0
    for k in range(n):
        if k == n // 2:
            model.set_payload(PAYLOADS[1])
            ref.set_payload(PAYLOADS[1])
        tau = _input(k)
        model.step(h, tau)
        sol = solve_ivp(lambda _t, s: np.concatenate(ref.derivatives(s[:6], s[6:], tau, zero)), (0, h), x,
                        method="DOP853", rtol=1e-10, atol=1e-12)
        x = sol.y[:, -1]
        err = max(err, np.abs(np.r_[model.eta, model.nu] - x).max())
    assert np.abs(x[6:]).max() > 0.05, "the test run must move the vehicle"
    assert err < 1e-6


def _run_split(params, h, n_substeps, t_end, input_period=0.05):
    """Run with the input of _input changing every input_period (a multiple of h)."""
    model = VehicleModel(params, nu0=[0.2, 0, 0.1, 0, 0.1, 0.2], n_substeps=n_substeps)
    steps_per_input = round(input_period / h)
    for k in range(round(t_end / h)):
        model.step(h, _input(k // steps_per_input))
    return np.r_[model.eta, model.nu]


def test_result_independent_of_step_split(params):
    """Same sub-step, different macro split: equal to round-off. Halving the sub-step: 4th-order error.

    The successive differences shrink by about 2^4 = 16 (bounds 11-23 exclude orders 3 and 5); |nu| in
    D_q has a kink at zero speed, so the ratio is only approximately 16.
    """
    a = _run_split(params, 0.05, 4, 3.0)
    b = _run_split(params, 0.025, 2, 3.0)
    assert np.abs(a - b).max() < 1e-12
    x2, x4, x8 = (_run_split(params, 0.05, n, 3.0) for n in (2, 4, 8))
    ratio = np.linalg.norm(x2 - x4) / np.linalg.norm(x4 - x8)
    assert 11 < ratio < 23


# --- errors -------------------------------------------------------------------------------------------

def test_state_error_on_nan_input(params):
    model = VehicleModel(params)
    run(model, 0.1, np.zeros(6))
    eta, nu = model.eta.copy(), model.nu.copy()
    with pytest.raises(VehicleStateError, match=r"t = 1\.5 s.*non-finite.*F_t \+ F_c.*not finite"):
        model.step(H, [0, 0, np.nan, 0, 0, 0], t=1.5)
    assert np.array_equal(model.eta, eta) and np.array_equal(model.nu, nu)
    assert issubclass(VehicleStateError, ArithmeticError)


def test_state_error_at_theta_limit(params):
    model = VehicleModel(params, eta0=[0, 0, 0, 0, math.radians(80), 0])
    with pytest.raises(VehicleStateError, match=r"theta = 8\d\.\d deg .*theta_max = 85\.0 deg.*reduce the pitch"):
        for k in range(1000):
            model.step(H, [0, 0, 0, 0, 20.0, 0], t=k * H)
    assert abs(model.eta[4]) < model.theta_max
    with pytest.raises(VehicleStateError, match="initial state"):
        VehicleModel(params, eta0=[0, 0, 0, 0, math.radians(-86), 0])
