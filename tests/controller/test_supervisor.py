"""The supervisor of the adaptive controller (fmus/controller/supervisor.py): silent while calm (the
controller's output and laws to the bit), and at the onset of instability freeze, fallback with a
bumpless blend, re-arm after the dwell; clear errors for bad settings."""
import numpy as np
import pytest

from fmus.controller.adaptive import AdaptiveController
from fmus.controller.supervisor import ADAPTING, FALLBACK, FROZEN, RECOVERING, Supervisor, SupervisorConfig

H = 0.01
REFERENCE = (np.zeros(6), np.zeros(6), np.zeros(6))


def drive(controller, poses, velocities):
    """F_t of every step for the given sequences of eta and nu (the reference at rest at the origin)."""
    return np.array([controller.step(H, eta, nu, *REFERENCE) for eta, nu in zip(poses, velocities)])


def wobble(steps, amplitude, rate=3.0, growth=0.0):
    """eta and nu of a pitch oscillation (rad) of `rate` rad/s whose amplitude grows at `growth` 1/s."""
    t = H * np.arange(steps)
    a = amplitude * np.exp(growth * t)
    eta, nu = np.zeros((steps, 6)), np.zeros((steps, 6))
    eta[:, 2] = 0.3 * a * np.sin(rate * t)
    eta[:, 4] = a * np.sin(rate * t)
    nu[:, 2] = 0.3 * a * rate * np.cos(rate * t)
    nu[:, 4] = a * rate * np.cos(rate * t)
    return eta, nu


def test_a_supervisor_that_never_trips_leaves_the_controller_to_the_bit():
    eta, nu = wobble(3000, 0.01)
    calm = SupervisorConfig(growth_limit=1e9, oscillation_limit=1e9, error_bound=(1e9,) * 6)
    plain, supervised = AdaptiveController(), AdaptiveController(supervisor=Supervisor(calm))
    assert np.array_equal(drive(plain, eta, nu), drive(supervised, eta, nu))
    assert np.array_equal(plain.U, supervised.U) and supervised.supervisor.events == []


def test_a_growing_oscillation_freezes_the_laws_then_blends_bumplessly_to_the_fallback():
    config = SupervisorConfig(escalate_time=0.5, blend_time=1.0, oscillation_limit=0.01,
                              error_bound=(0.1, 0.1, 0.1, 1.0, 1.0, 1.0))
    controller = AdaptiveController(supervisor=Supervisor(config))
    supervisor = controller.supervisor
    eta, nu = wobble(1500, 0.002, growth=0.4)          # 0.11 deg growing to 0.046 rad in 7.5 s
    stages, blends, forces, U = [], [], [], []
    for e, n in zip(eta, nu):
        forces.append(controller.step(H, e, n, *REFERENCE))
        stages.append(supervisor.stage)
        blends.append(supervisor.blend)
        U.append(controller.U[15, 0, 0] + controller.U[6, 4, 4])
    stages, blends, forces, U = map(np.array, (stages, blends, forces, U))
    frozen = int(np.argmax(stages == FROZEN))
    fallback = int(np.argmax(stages == FALLBACK))
    assert 0 < frozen < fallback and (fallback - frozen) * H >= 0.5 - 1e-9
    assert supervisor.events[0][1:] == ("frozen", "oscillation")
    assert supervisor.events[1][1] == "fallback"
    assert np.all(U[frozen:] == U[frozen])                # the laws hold from the freeze on
    ramp = np.diff(blends[fallback:])
    assert ramp.max() <= H / config.blend_time + 1e-12 and blends[-1] == 1.0     # no jump in the blend
    assert blends[fallback] == 0.0                        # the step that enters the fallback is unchanged


def test_calm_again_after_a_fallback_re_arms_after_the_dwell_and_the_blend():
    config = SupervisorConfig(dwell=2.0, blend_time=0.5, recover_time=1.0)
    controller = AdaptiveController(supervisor=Supervisor(config))
    supervisor = controller.supervisor
    eta = np.zeros(6)
    eta[2] = 0.2                                          # 0.2 m off: the error passes its bound at once
    for _ in range(100):
        controller.step(H, eta, np.zeros(6), *REFERENCE)
    assert supervisor.stage == FALLBACK and supervisor.cause == 3
    times = {}
    for k in range(2000):                                 # back on the reference, at rest
        controller.step(H, np.zeros(6), np.zeros(6), *REFERENCE)
        times.setdefault(supervisor.stage, k * H)
    assert supervisor.stage == ADAPTING and supervisor.blend == 0.0
    assert times[RECOVERING] >= 2.0 and times[ADAPTING] >= times[RECOVERING] + 1.0 - 1e-9
    assert [stage for _, stage, _ in supervisor.events] == ["frozen", "fallback", "recovering", "adapting"]


@pytest.mark.parametrize("change, message", [
    (dict(growth_limit=0.0), "growth_limit must be finite and > 0"),
    (dict(band=(5.0, 1.0)), "w_lo < w_hi"),
    (dict(calm_fraction=1.5), "calm_fraction must be in"),
    (dict(recover_fraction=0.0), "recover_fraction must be in"),
    (dict(error_bound=(0.1, 0.1, -1.0, 0.1, 0.1, 0.1)), "error_bound must be finite and > 0"),
])
def test_bad_settings_are_refused_by_name(change, message):
    with pytest.raises(ValueError, match=message):
        Supervisor(SupervisorConfig(**change))


def test_a_transient_that_only_freezes_lets_the_laws_advance_again_after_the_freeze_dwell():
    # a pick-up's burst of adaptation, not an instability: growth fires, the freeze silences it, the
    # loop is calm, and the laws advance again after freeze_dwell (not the fallback's 30 s dwell)
    config = SupervisorConfig(growth_limit=1e-6, growth_arm_time=0.0, freeze_dwell=0.5, escalate_time=10.0)
    controller = AdaptiveController(supervisor=Supervisor(config))
    supervisor = controller.supervisor
    eta = np.zeros(6)
    eta[2] = 0.001                                        # 1 mm off: the laws move, the error is calm
    stages = [None]
    for _ in range(200):
        controller.step(H, eta, np.zeros(6), *REFERENCE)
        if supervisor.stage != stages[-1]:
            stages.append(supervisor.stage)
        if supervisor.stage == FROZEN:
            supervisor.config.growth_limit = 1e9          # the burst is over
    assert stages[1:4] == [ADAPTING, FROZEN, ADAPTING]
    frozen, adapting = supervisor.events[0][0], supervisor.events[1][0]
    assert supervisor.events[0][2] == "growth" and adapting - frozen == pytest.approx(0.5, abs=2 * H)


def test_the_fallback_hands_its_integral_to_the_bias_bumplessly_when_it_recovers():
    # a constant pitch moment held by the fallback's integral: at the re-arm that action moves into the
    # adaptive law's bias b_2, F_t does not jump, and the pose stays where the integral held it
    config = SupervisorConfig(dwell=1.0, blend_time=0.1, recover_time=1.0, K_i=(100.0,) * 6)
    controller = AdaptiveController(supervisor=Supervisor(config))
    supervisor = controller.supervisor
    eta = np.zeros(6)
    eta[4] = 0.3                                          # past the pitch bound at once: fallback
    for _ in range(20):
        controller.step(H, eta, np.zeros(6), *REFERENCE)
    assert supervisor.stage == FALLBACK
    eta[4] = 0.01                                         # small and calm: the integral builds up
    forces, stages, biases = [], [], []
    for _ in range(300):
        forces.append(controller.step(H, eta, np.zeros(6), *REFERENCE))
        stages.append(supervisor.stage)
        biases.append(controller.bias.copy())
    stages, forces, biases = np.array(stages), np.array(forces), np.array(biases)
    k = int(np.argmax(stages == RECOVERING))
    assert k > 0 and np.all(biases[:k] == biases[0])
    xi = supervisor.config.K_i[4] * 0.01 * H * (k + 1)    # the integral's pitch moment at the hand-over, ~
    assert biases[k][4] < -0.5 * xi                        # b_2 took it over (a restoring moment, sign -)
    jumps = np.abs(np.diff(forces[:, 4]))
    assert jumps[k - 1] <= 2 * np.median(jumps[k - 20:k]) + 1e-9      # no bump at the hand-over


def test_the_fallback_starts_its_integral_where_the_adaptive_law_held_its_static_loads():
    # steady inputs and frozen estimates that carry a load the fallback's own terms do not: at a trip the
    # fallback's integral starts at that load (bumpless transfer), so F_t after the blend is the same
    rng = np.random.default_rng(5)
    U0 = 5.0 * rng.normal(size=(16, 6, 6))
    U0[13], U0[14] = np.diag(np.diag(U0[13])), np.diag(np.diag(U0[14]))
    controller = AdaptiveController(U0=U0, gammas=0.0, supervisor=Supervisor(SupervisorConfig(
        error_bound=(1e9,) * 6, tau_max=(1e9,) * 6, K_i=(50.0,) * 6)))
    supervisor = controller.supervisor
    eta = np.array([0.0, 0.0, 0.001, 0.0, 0.001, 0.0])
    nu = np.array([0.3, 0.0, 0.05, 0.0, 0.02, 0.0])
    reference = (np.zeros(6), np.array([0.3, 0.0, 0.05, 0.0, 0.0, 0.0]), np.zeros(6))
    for _ in range(1500):                                 # 15 s: the offset's low-pass settled
        before = controller.step(H, eta, nu, *reference)
    own = supervisor._proportional(controller)           # the fallback's terms without the integral
    assert np.abs(before - own).max() > 1.0               # a load the fallback's own terms do not hold
    supervisor.tau_max[:] = 1e-3                          # the demand detector fires: fallback at once
    for _ in range(10):                                   # through the 0.05 s blend
        after = controller.step(H, eta, nu, *reference)
    assert supervisor.stage == FALLBACK and supervisor.blend == 1.0
    np.testing.assert_allclose(after, before, atol=0.02 * np.abs(before - own).max())


@pytest.mark.parametrize("freeze_dwell", [0.1, 2.0, 5.0])
def test_the_freeze_lasts_the_freeze_dwell_in_whole_steps_not_a_float_sum_of_steps(freeze_dwell):
    # ten 10 ms steps sum to 0.09999999999999999 s, 200 to 2.0000000000000013 s, 500 to 4.999999999999938 s:
    # the freeze, counted in steps, lasts freeze_dwell / h steps however such a sum rounds (common/clock.py)
    config = SupervisorConfig(growth_limit=1e-6, growth_arm_time=0.0, freeze_dwell=freeze_dwell,
                              escalate_time=10.0)
    controller = AdaptiveController(supervisor=Supervisor(config))
    supervisor = controller.supervisor
    eta = np.zeros(6)
    eta[2] = 0.001
    frozen = 0
    for _ in range(600):
        controller.step(H, eta, np.zeros(6), *REFERENCE)
        if supervisor.stage == FROZEN:
            supervisor.config.growth_limit = 1e9
            frozen += 1
        elif frozen:
            break
    assert supervisor.stage == ADAPTING and frozen == round(freeze_dwell / H)


def test_a_demand_over_its_limit_falls_back_in_that_very_step_and_the_limit_sums_the_dofs():
    # the demand sums |F_k| / tau_max_k: two DOFs at 0.6 of their limits each trip it where neither alone
    # does; the step whose adaptive output passes the limit is already trip_blend the fixed-gain law's
    config = SupervisorConfig(growth_limit=1e9, oscillation_limit=1e9, error_bound=(1e9,) * 6, tau_max=(10.0,) * 6)
    eta, nu = np.zeros(6), np.zeros(6)
    nu[3] = nu[4] = -1.2                                  # K_v = 5 N m s/rad: 6 N m in roll and pitch
    plain = AdaptiveController(gammas=0.0).step(H, eta, nu, *REFERENCE)
    controller = AdaptiveController(gammas=0.0, supervisor=Supervisor(config))
    supervisor = controller.supervisor
    assert supervisor._demand_of(plain) == pytest.approx(1.2) and np.abs(plain).max() == pytest.approx(6.0)
    F = controller.step(H, eta, nu, *REFERENCE)
    assert supervisor.stage == FALLBACK and supervisor.events == [(0.0, "fallback", "demand")]
    fallback = supervisor._proportional(controller)       # the fallback law (its integral starts at 0 here)
    np.testing.assert_allclose(F, 0.5 * plain + 0.5 * fallback, atol=1e-12)
    assert supervisor._demand_of(F) < supervisor._demand_of(plain)       # the fallback's half damping
    assert supervisor.blend == pytest.approx(0.5 + H / config.blend_time)  # the rest over blend_time
