"""Thruster observer of section 3.3, eqs (32)-(41): an inverse of the driver dynamics fed by tau_d."""
