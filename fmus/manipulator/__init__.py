"""Manipulator unit: the Reach Alpha 5 on the moving vehicle (servos, Newton-Euler dynamics with link
hydrodynamics, grasp), and the arm's reference for a pick-up (docs/manipulator.md)."""
