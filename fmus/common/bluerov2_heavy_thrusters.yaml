# The 8 Blue Robotics T200 thrusters of the BlueROV2 Heavy: geometry, static characteristic, driver dynamics.
# Read by fmus/common/thruster_bank.py (load_thruster_data). Every number comes from the published sources
# below (tag in brackets) or is labelled DERIVED / ASSUMED.
#
# Source tags:
#   [vB]    von Benzon et al. 2022, J. Mar. Sci. Eng. 10(12):1898, Table A1 (BlueROV2 Heavy), values as copied into
#           ViktorNfa/bluerov2_dynamics BlueROV2.py and fossen/BlueROV2.py.
#   [Wu]    C.-J. Wu 2018, Flinders MEng thesis (values from OsloMet-OceanLab/BlueROV2 BlueRov_m_script.m).
#   [AAU]   AAU-Underwater-Robot-Lab/ROS_BlueROV2 src/bluerov2_thruster/config/bluerov2_heavy/thruster_placement.yaml
#   [T200]  Blue Robotics T200 published performance data, "T200-Public-Performance-Data-10-20V-September-2019.xlsx".
#           The fits are our own least-squares fits to these data ("DERIVED").
# Labels: DERIVED = computed from the sourced values; ASSUMED = a choice or guess with no source.

type: "Blue Robotics T200"
frame: "body-fixed FRD (x forward, y starboard, z down); origin O' = CO (CG of the bare vehicle, as in [vB])"
layout: "T1-T4 horizontal, in the plane, axes at 45 deg; T5-T8 vertical"
numbering_note: "Numbering as in [vB]/[Wu]: 1 front-starboard, 2 front-port, 3 rear-starboard, 4 rear-port (same order for 5-8)."

# Positions are relative to CO (FRD). [vB] gives r1234 = (0.156, 0.111, 0.085) and r5678 = (0.120, 0.218, 0.0),
# rotated about z; [AAU] thruster_placement.yaml lists the same numbers; they reproduce the [Wu] TCM exactly.
# Direction d = thrust unit vector for a positive command ([vB] convention: vertical thrusters push up, -z).
# 0.7071 stands for 1/sqrt(2): configuration_matrix() normalises every d to unit length.
# ViktorNfa notes that the orientation angle [vB] gives for T3 is wrong; with the corrected value (3*pi/2) the
# matrix matches [Wu].
units:
  - {id: 1, r: [ 0.156,  0.111, 0.085], d: [ 0.7071, -0.7071,  0.0]}
  - {id: 2, r: [ 0.156, -0.111, 0.085], d: [ 0.7071,  0.7071,  0.0]}
  - {id: 3, r: [-0.156,  0.111, 0.085], d: [-0.7071, -0.7071,  0.0]}
  - {id: 4, r: [-0.156, -0.111, 0.085], d: [-0.7071,  0.7071,  0.0]}
  - {id: 5, r: [ 0.120,  0.218, 0.000], d: [0.0, 0.0, -1.0]}
  - {id: 6, r: [ 0.120, -0.218, 0.000], d: [0.0, 0.0, -1.0]}
  - {id: 7, r: [-0.120,  0.218, 0.000], d: [0.0, 0.0, -1.0]}
  - {id: 8, r: [-0.120, -0.218, 0.000], d: [0.0, 0.0, -1.0]}

# DERIVED: tau = T_matrix @ f, columns [d; r x d], rows X, Y, Z, K, M, N (printed to 4 digits). Kept only to
# check the matrix that the code builds from `units`. The [Wu] TCM is identical except that columns 6 and 7
# have the opposite sign (propeller handedness).
T_matrix:
  - [ 0.7071,  0.7071, -0.7071, -0.7071,  0.0,    0.0,    0.0,    0.0  ]
  - [-0.7071,  0.7071, -0.7071,  0.7071,  0.0,    0.0,    0.0,    0.0  ]
  - [ 0.0,     0.0,     0.0,     0.0,    -1.0,   -1.0,   -1.0,   -1.0  ]
  - [ 0.0601, -0.0601,  0.0601, -0.0601, -0.218,  0.218, -0.218,  0.218]
  - [ 0.0601,  0.0601, -0.0601, -0.0601,  0.120,  0.120, -0.120, -0.120]
  - [-0.1888,  0.1888,  0.1888, -0.1888,  0.0,    0.0,    0.0,    0.0  ]

# Static characteristic C(n) of eqs 14/16 at 16 V: thrust = k_fwd*n*|n| for n >= 0, k_rev*n*|n| for n < 0 (n in rpm).
# [T200] data, DERIVED least-squares fits through the origin.
static_characteristic:
  voltage: 16.0            # V
  k_fwd: 4.072e-6          # N/rpm^2 = 3.713e-4 N/(rad/s)^2; rms error 0.48 N
  k_rev: 3.247e-6          # N/rpm^2 = 2.961e-4 N/(rad/s)^2; rms error 0.53 N
  max_rpm_fwd: 3533        # [T200], PWM 1900 us
  max_rpm_rev: 3465        # [T200], PWM 1100 us (magnitude)
  max_thrust_fwd: 51.44    # N (5.25 kgf) at 3533 rpm [T200]
  max_thrust_rev: 39.91    # N (4.07 kgf) at 3465 rpm [T200]
  table_pwm_rpm_thrustN: [[1100, -3465, -39.91], [1200, -2865, -26.56], [1300, -2140, -14.10], [1400, -1246, -4.72],
                          [1500, 0, 0.0], [1600, 1237, 5.92], [1700, 2129, 17.88], [1800, 2888, 33.54], [1900, 3533, 51.44]]   # [T200]; rpm sign added

# Driver dynamics n(s) = G(s) n_r(s) (eq 15, garbled in print, read as a linear driver: docs/thrusters.md),
# identical for the 8 thrusters.
dynamics:
  vB_transfer_function: "F_dyn/F_static = (6136 s + 108700)/(s^3 + 89 s^2 + 9258 s + 108700)"   # unity DC gain; ViktorNfa fossen/BlueROV2.py ThrusterLag ("following the main paper" [vB]); reference only, not simulated
  vB_poles: ["-37.92+82.60j", "-37.92-82.60j", "-13.16"]   # DERIVED; zero at -17.7; relative degree 2
  first_order_tau: 0.020     # s; G = 1/(tau s + 1); DERIVED least-squares fit to the step response of the TF above. ASSUMED to apply to rpm.
  second_order: {wn: 104.0, zeta: 0.92}   # rad/s, -; G = wn^2/(s^2 + 2 zeta wn s + wn^2); DERIVED least-squares fit to the same step response
  # ASSUMED choice: the second-order fit has the relative degree of the [vB] TF (2) and the smaller fit error
  # (rms 0.049 against 0.057 for the first-order fit over 0.4 s of the unit step response; DERIVED).
  default_order: 2
