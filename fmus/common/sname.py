"""SNAME names of the 6 degrees of freedom and their SI units, shared by every unit's interface.

eta = [x y z phi theta psi] (earth-fixed NED), nu = [u v w p q r] (body frame at O'), and the
generalised forces X Y Z K M N (body frame at O').
"""
ETA = ("x", "y", "z", "phi", "theta", "psi")
NU = ("u", "v", "w", "p", "q", "r")
DOF = ("X", "Y", "Z", "K", "M", "N")
ETA_UNITS = ["m"] * 3 + ["rad"] * 3
NU_UNITS = ["m/s"] * 3 + ["rad/s"] * 3
FORCE_UNITS = ["N"] * 3 + ["N.m"] * 3
ACC_UNITS = ["m/s2"] * 3 + ["rad/s2"] * 3             # nu_dot

# A symmetric 6 x 6 inertia (an arm's reflected inertia M_m, docs/manipulator.md) as interface variables:
# its upper triangle, row by row (M_m_11, M_m_12, .., M_m_66), and the unit of entry (i, j).
UPPER_TRIANGLE = [(i, j) for i in range(6) for j in range(i, 6)]


def inertia_unit(i, j):
    """kg, kg.m or kg.m2 for entry (i, j) of a 6 x 6 inertia (0-based; rows and columns 3-5 angular)."""
    return ("kg", "kg.m", "kg.m2")[(i > 2) + (j > 2)]

