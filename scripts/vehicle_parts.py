"""Derive the `parts:` of the two default vehicle files (bluerov2_heavy.yaml, bluerov2_heavy_no_arm.yaml) so
that they lump (fmus/vehicle/parts.py) to the single rigid body those files held before, to round-off:
the shipped missions' results stay as they are.

The parts are the ones their headers name: the bare BlueROV2 Heavy [vB] (13.5 kg, 0.0134 m3, G at O',
B at [0, 0, -0.01], inertia diag(0.26, 0.23, 0.37) about G), the arm lumped as a point [KD] (1.272 kg,
0.573e-3 m3; bluerov2_heavy.yaml only) and the trim foam. The earlier files rounded the lumped values
(to 4 digits in bluerov2_heavy.yaml, 8 in the other); so that the parts reproduce them exactly:
  - the positions of the arm point and the foam (ASSUMED or DERIVED there) are solved from the old
    lumped r_G (and, with two point parts, r_B): they differ from the ASSUMED [0.29, 0, 0.15] and
    [0.225, 0, -0.12] by < 0.5 mm, from scripts/trim_no_arm.py's foam by < 1e-7 m;
  - what is left of r_B (no-arm file: 1.4e-8 m) and of I_O (< 5e-5 kg m2) goes to the [vB] body's centre of
    buoyancy and own inertia, whose published values have one and two digits.

    python scripts/vehicle_parts.py       # prints the parts of both files
"""
import numpy as np

from fmus.vehicle.parts import inertia_tensor, point_inertia

M_VB, V_VB = 13.5, 0.0134
R_B_VB = np.array([0.0, 0.0, -0.01])

OLD = {   # the rigid_body entries of the two files before they were given as parts
    "bluerov2_heavy.yaml": dict(m=15.257, V=0.015359, r_G=[0.0313, 0.0, 0.0087], r_B=[0.0311, 0.0, -0.0140],
                                I=dict(Ix=0.2956, Iy=0.3971, Iz=0.5015, Ixy=0.0, Ixz=0.0422, Iyz=0.0)),
    "bluerov2_heavy_no_arm.yaml": dict(m=13.985064, V=0.014785897, r_G=[0.00872289, 0.0, -0.00416213],
                                       r_B=[0.0235727, 0.0, -0.02031041],
                                       I=dict(Ix=0.26698492, Iy=0.26766462, Iz=0.40067970, Ixy=0.0,
                                              Ixz=-0.01463883, Iyz=0.0)),
}
POINTS = {"bluerov2_heavy.yaml": [("arm", 1.272, 0.573e-3), ("foam", 0.485, 1.386e-3)],
          "bluerov2_heavy_no_arm.yaml": [("foam", 0.485064, 1.385897e-3)]}


def derive(old, points):
    """(positions of the point parts, the [vB] body's r_B and own inertia I_G)."""
    m, V = old["m"], old["V"]
    first_G, first_B = m * np.array(old["r_G"]), V * np.array(old["r_B"]) - V_VB * R_B_VB
    masses = np.array([p[1] for p in points])
    volumes = np.array([p[2] for p in points])
    if len(points) == 2:           # two points: both centres reproduced by the positions
        A = np.array([masses, volumes])
        r = np.linalg.solve(A, np.array([first_G, first_B]))
        r_B_vb = R_B_VB.copy()
    else:                          # one point: r_G by its position, the rest of r_B to the [vB] body
        r = np.array([first_G / masses[0]])
        r_B_vb = (V * np.array(old["r_B"]) - volumes[0] * r[0]) / V_VB
    I_old = inertia_tensor(**old["I"])
    I_vb = I_old - sum(point_inertia(mi, ri) for mi, ri in zip(masses, r))
    return r, r_B_vb, I_vb


def main():
    for name, old in OLD.items():
        r, r_B_vb, I = derive(old, POINTS[name])
        print(f"{name}:\n  rigid body [vB]: r_B {[float(v) for v in r_B_vb]}")
        print(f"    inertia about G: Ix {float(I[0, 0])!r}, Iy {float(I[1, 1])!r}, Iz {float(I[2, 2])!r}, Ixy {float(-I[0, 1])!r}, "
              f"Ixz {float(-I[0, 2])!r}, Iyz {float(-I[1, 2])!r}")
        for (part, mass, volume), position in zip(POINTS[name], r):
            print(f"  {part}: mass {mass}, volume {volume}, position {[float(v) for v in position]}")


if __name__ == "__main__":
    main()
