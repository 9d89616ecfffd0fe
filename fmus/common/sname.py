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
