"""Thruster unit: 8 T200 drivers (33)-(34) with rpm saturation, characteristic C (16) and F_t = B f (13)."""
