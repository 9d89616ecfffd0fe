"""Derive the trim foam of fmus/vehicle/bluerov2_heavy_no_arm.yaml: the BlueROV2 Heavy [vB] plus a foam block
that makes vehicle + foam + the Reach Alpha 5 in its stowed pose float with B - W = +1.0 N and no pitch
moment level (x_G W = x_B B), foam density 350 kg/m^3 at z = -0.12 m (both ASSUMED, as in
bluerov2_heavy.yaml). Prints the rigid_body entries of the data file.

    python scripts/trim_no_arm.py
"""
import numpy as np

from fmus.manipulator.data import ArmData
from fmus.manipulator.dynamics import ArmDynamics
from fmus.manipulator.schedule import STOW

G, RHO = 9.82, 1000.0                                       # vehicle.yaml environment
M_BARE, V_BARE = 13.5, 0.0134                               # [vB]
R_B_BARE = np.array([0.0, 0.0, -0.01])                      # [vB]; r_G = 0 (O' = CG of the bare vehicle)
I_BARE = np.diag([0.26, 0.23, 0.37])                        # [vB]
RHO_FOAM, Z_FOAM, MARGIN = 350.0, -0.12, 1.0                # ASSUMED


def trim(arm, q):
    """(foam volume m^3, foam x m) for the arm at q, and the arm's (m, c, V, b)."""
    m_a, c_a, V_a, b_a = ArmDynamics(arm, q, RHO, G).mass_properties()
    V_f = (MARGIN / G + M_BARE + m_a - RHO * (V_BARE + V_a)) / (RHO - RHO_FOAM)
    x_f = (RHO * V_a * b_a[0] - m_a * c_a[0]) / (V_f * (RHO_FOAM - RHO))
    return V_f, x_f, (m_a, c_a, V_a, b_a)


def main():
    arm = ArmData.from_yaml()
    V_f, x_f, (m_a, c_a, V_a, b_a) = trim(arm, np.array(STOW))
    m_f = RHO_FOAM * V_f
    r_f = np.array([x_f, 0.0, Z_FOAM])
    m, V = M_BARE + m_f, V_BARE + V_f
    r_G = m_f * r_f / m
    r_B = (V_BARE * R_B_BARE + V_f * r_f) / V
    I = I_BARE + m_f * (r_f @ r_f * np.eye(3) - np.outer(r_f, r_f))
    print(f"stowed arm: m {m_a:.4f} kg, c {np.round(c_a, 5).tolist()} m, V {V_a:.4e} m3, b {np.round(b_a, 5).tolist()} m")
    print(f"foam: volume {V_f:.6e} m3, mass {m_f:.6f} kg, at {np.round(r_f, 7).tolist()} m")
    print(f"  mass: {m:.6f}\n  volume: {V:.9f}\n  r_G: {np.round(r_G, 8).tolist()}\n  r_B: {np.round(r_B, 8).tolist()}")
    print(f"  inertia_O: {{Ix: {I[0, 0]:.8f}, Iy: {I[1, 1]:.8f}, Iz: {I[2, 2]:.8f}, Ixy: 0.0, "
          f"Ixz: {-I[0, 2]:.8f}, Iyz: 0.0}}")
    roll = G * (m_a * c_a[1]) - RHO * G * V_a * b_a[1]
    print(f"left: roll moment of the stowed arm {roll:.4f} N m (links' y offsets)")


if __name__ == "__main__":
    main()
