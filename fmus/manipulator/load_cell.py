"""A six-axis load cell between the arm's base and the vehicle: what a controller can measure of the arm.

On the communication-step grid it samples the wrench F_m of the arm and the object on the vehicle (M7) at
each communication point, adds white noise N(0, sigma^2) (sigma_force on X Y Z, sigma_moment on K M N,
drawn from its own random stream, SeedSequence(seed)) and outputs the sample `latency` later (rounded up
to whole steps), held in between. Before the first step it shows the initial wrench without noise. The
measured wrench is an input of the controller's F_c channel (eq 24) when a scenario connects it.
"""
import math

import numpy as np

from ..common.clock import whole_steps


class LoadCell:
    """Sampled, noisy, delayed wrench F_m (6,); `y` is the measurement shown."""

    def __init__(self, latency=0.0, sigma_force=0.0, sigma_moment=0.0, seed=0):
        for name, value in (("load_cell_latency", latency), ("load_cell_sigma_force", sigma_force),
                            ("load_cell_sigma_moment", sigma_moment)):
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} = {value} must be finite and >= 0")
        self.latency = float(latency)
        self.sigma = np.repeat([float(sigma_force), float(sigma_moment)], 3)
        self.rng = np.random.default_rng(np.random.SeedSequence(int(seed)))
        self.y = np.zeros(6)
        self._ring = None
        self._k = 0

    def reset(self, wrench):
        """Show the initial wrench (no noise) until the first sample is due."""
        self.y[:] = wrench
        self._ring = None
        self._k = 0

    def sample(self, h, wrench):
        """Communication point after a step of h: take a sample of `wrench` and show the one due now."""
        if self._ring is None:
            delay = whole_steps(self.latency, h)
            self._ring = np.tile(self.y, (delay + 1, 1))
        self._k += 1
        length = len(self._ring)
        slot = self._ring[self._k % length]
        slot[:] = wrench
        if self.sigma.any():
            slot += self.sigma * self.rng.standard_normal(6)
        self.y[:] = self._ring[(self._k + 1) % length] if length > 1 else slot
        return self.y
