"""The thruster observer's gain k_n (eqs 38-40) as it follows the sensors (docs/observer.md, "Limits";
docs/robustness.md, "Settings that follow the sensors")."""
from ..common.clock import every_step
from .model import DEFAULT_K_N

FRESH_K_N = 2.0


def observer_settings(rates, latencies, pose_groups, h, measurement_steps, loop_steps):
    """{"k_n": ...}: DEFAULT_K_N while the position and velocity fixes are held between samples, FRESH_K_N
    when either group is sampled at every step."""
    fresh = any(every_step(rates[g], h) for g in ("position", "depth", "velocity"))
    return {"k_n": FRESH_K_N if fresh else DEFAULT_K_N}
