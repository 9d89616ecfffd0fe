# The BlueROV2 Heavy with its trim foam and WITHOUT the arm: the vehicle's data when the Reach Alpha 5 is a
# unit of its own (fmus/manipulator/, docs/manipulator.md), which brings its links' mass, buoyancy and
# inertia through its wrench and its reflected inertia. Added mass and damping of the bare vehicle [vB].
#
# Source tags (published sources; every number below carries its tag or a DERIVED / ASSUMED label):
#   [vB]   von Benzon et al. 2022, J. Mar. Sci. Eng. 10(12):1898, Table A1 (BlueROV2 Heavy), as copied into
#          public implementations (the paper text itself was not read).
#   [KD]   Reach Robotics, "Reach Alpha MKII Kinematic and Dynamic Properties", v7, 2022 (arm masses, volumes).
# DERIVED = computed by us from sourced values; ASSUMED = a choice with no source.
#
# The foam is re-trimmed for the STOWED arm (q = [pi, 1.35, 2.85, 0] rad, fmus/manipulator/schedule.py): its
# volume and x are DERIVED (scripts/trim_no_arm.py) so that vehicle + foam + stowed arm float with
# B - W = +1.0 N (ASSUMED margin, as in bluerov2_heavy.yaml) and no pitch moment level (x_G W = x_B B);
# foam density 350 kg/m^3 and height z = -0.12 m ASSUMED as in bluerov2_heavy.yaml. Left: a roll moment of
# 0.019 N m from the links' small y offsets [KD].
# Conventions as in bluerov2_heavy.yaml (docs/vehicle.md).

environment:
  g: 9.82                          # m/s^2; value used in the [vB] implementation
  rho: 1000.0                      # kg/m^3; fresh water, as in the [vB] implementation

parts:                             # lumped about O' = CO by fmus/vehicle/parts.py (docs/vehicle.md, "Parts"):
                                   # m = 13.985064 kg, V = 0.014785897 m^3, r_G = [0.00872289, 0, -0.00416213] m,
                                   # r_B = [0.0235727, 0, -0.02031041] m, I_O: Ix 0.26698492, Iy 0.26766462,
                                   # Iz 0.40067970, Ixz -0.01463883 kg m^2: the values (8 digits) this file held as
                                   # one rigid body (scripts/trim_no_arm.py), reproduced exactly (scripts/vehicle_parts.py)
  frame: FRD
  rigid_body:
    name: BlueROV2 Heavy [vB]
    mass: 13.5                     # kg [vB]
    volume: 0.0134                 # m^3 [vB]
    r_G: [0.0, 0.0, 0.0]           # m; O' is the bare vehicle's centre of gravity [vB]
    r_B: [1.4420864032773096e-08, 0.0, -0.010000004728016387]
                                   # m; [vB] [0, 0, -0.01]; the digits beyond (< 2e-8 m) absorb the 8-digit rounding
                                   # of the earlier lumped r_B (DERIVED)
    inertia: {about: G, Ix: 0.26000000453768185, Iy: 0.23000003592532858, Iz: 0.37000003138764676, Ixy: 0.0, Ixz: -1.5441804951041305e-08, Iyz: 0.0}
                                   # kg m^2; [vB] diag(0.26, 0.23, 0.37); the digits beyond (< 4e-8 kg m^2) absorb
                                   # the rounding of the earlier lumped I_O (DERIVED)
  buoyant_volumes:
    - name: trim foam
      volume: 1.385897e-3          # m^3; DERIVED (scripts/trim_no_arm.py): B - W = +1.0 N with the stowed arm
      mass: 0.485064               # kg; at ASSUMED 350 kg/m^3
      position: [0.25149294714709813, 0.0, -0.11999994727772005]
                                   # m; x DERIVED (no pitch moment with the stowed arm: scripts/trim_no_arm.py gives
                                   # 0.2514931), z ASSUMED -0.12; solved to the earlier 8-digit r_G (< 1e-7 m from them)

added_mass:                        # [vB] (sign per Fossen); foam contribution ASSUMED negligible
  X_udot: -6.36                    # kg; another copy of [vB] gives 6.3567
  Y_vdot: -7.12                    # kg; alternative copy 7.1206
  Z_wdot: -18.68                   # kg; alternative copy 18.6863
  K_pdot: -0.189                   # kg m^2; alternative copy 0.1858
  M_qdot: -0.135                   # kg m^2; alternative copy 0.1348
  N_rdot: -0.222                   # kg m^2; alternative copy 0.2215

linear_damping:                    # [vB]; foam contribution ASSUMED negligible
  X_u: -13.7                       # N s/m
  Y_v: 0.0                         # N s/m; zero in [vB]
  Z_w: -33.0                       # N s/m
  K_p: 0.0                         # N m s/rad; zero in [vB]
  M_q: -0.8                        # N m s/rad
  N_r: 0.0                         # N m s/rad; zero in [vB]

quadratic_damping:                 # [vB]; foam contribution ASSUMED negligible
  X_uu: -141.0                     # N s^2/m^2
  Y_vv: -217.0                     # N s^2/m^2
  Z_ww: -190.0                     # N s^2/m^2
  K_pp: -1.19                      # N m s^2/rad^2; 1.192 in another copy
  M_qq: -0.47                      # N m s^2/rad^2; one other copy gives 0.4
  N_rr: -1.5                       # N m s^2/rad^2

payload:                           # a lumped payload (payload_mass input); with the arm unit the object is the arm's (0 here)
  grip_point: [0.45, 0.0, 0.30]    # m, FRD about O'; ASSUMED, about 0.32 m from the arm mount, forward and down
  density: 2700.0                  # kg/m^3; ASSUMED granite/rock sample: 1 kg weighs 6.18 N in water, 2.25 kg 13.91 N
