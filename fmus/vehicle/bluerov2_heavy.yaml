# Default vehicle of the case study: BlueROV2 Heavy with a Reach Alpha 5 arm in a fixed working pose and
# trim foam, taken as one rigid body (vehicle [vB], arm [KD] and foam combined, DERIVED), with the added
# mass and damping of the bare vehicle [vB].
#
# Source tags (published sources; every number below carries its tag or a DERIVED / ASSUMED label):
#   [vB]   von Benzon et al. 2022, J. Mar. Sci. Eng. 10(12):1898, Table A1 (BlueROV2 Heavy), as copied into
#          public implementations (the paper text itself was not read).
#   [KD]   Reach Robotics, "Reach Alpha MKII Kinematic and Dynamic Properties", v7, 2022 (arm masses, volumes).
# DERIVED = computed by us from sourced values (point masses about O'); ASSUMED = a choice with no source.
#
# Conventions (model side, see docs/vehicle.md):
#   body frame FRD (x forward, y starboard, z down), earth frame NED; SI units.
#   Origin O' = CO = centre of gravity of the bare BlueROV2 Heavy, the origin of [vB]. The navigation
#   sensor is ASSUMED to sit at this point (the paper puts O' at the navigation sensor).
#   Hydrodynamic derivatives are given with Fossen's names and signs (negative). The loader turns them into
#   the positive matrices used by the model:
#     M_a = -diag(X_udot, Y_vdot, Z_wdot, K_pdot, M_qdot, N_rdot)
#     D_l = -diag(X_u, Y_v, Z_w, K_p, M_q, N_r)
#     D_q[i] = 6x6 zero matrix with the single entry (i, i) = -X_uu, -Y_vv, ... (eq 11)
#   Full matrices may be given instead, already in the model's (positive) convention:
#     added_mass: {matrix: <6x6>}, linear_damping: {matrix: <6x6>},
#     quadratic_damping: {matrices: <six 6x6 matrices D_q1 ... D_q6>}

environment:
  g: 9.82                          # m/s^2; value used in the [vB] implementation
  rho: 1000.0                      # kg/m^3; fresh water, as in the [vB] implementation. ASSUMED the coefficients also hold at sea.

parts:                             # lumped about O' = CO by fmus/vehicle/parts.py (docs/vehicle.md, "Parts"):
                                   # m = 15.257 kg, V = 0.015359 m^3 (B - W = +1.0 N in fresh water, ASSUMED margin),
                                   # r_G = [0.0313, 0, 0.0087], r_B = [0.0311, 0, -0.0140] m (BG = 0.0226 m),
                                   # I_O: Ix 0.2956, Iy 0.3971, Iz 0.5015, Ixz 0.0422 kg m^2: the rounded values this
                                   # file held as one rigid body, reproduced exactly (scripts/vehicle_parts.py).
  frame: FRD
  rigid_body:
    name: BlueROV2 Heavy [vB]
    mass: 13.5                     # kg [vB]
    volume: 0.0134                 # m^3 [vB]
    r_G: [0.0, 0.0, 0.0]           # m; O' is the bare vehicle's centre of gravity [vB]
    r_B: [0.0, 0.0, -0.01]         # m [vB]
    inertia: {about: G, Ix: 0.2597940114073556, Iy: 0.23002491083428644, Iz: 0.37023089942693077, Ixy: 0.0, Ixz: -4.308462117637302e-05, Iyz: 0.0}
                                   # kg m^2; [vB] diag(0.26, 0.23, 0.37), no products; the digits beyond [vB]'s two
                                   # (< 2.1e-4 kg m^2) absorb the 4-digit rounding of the earlier lumped I_O (DERIVED)
  point_masses:
    - name: Reach Alpha 5 arm, lumped in its working pose
      mass: 1.272                  # kg [KD]
      volume: 0.573e-3             # m^3 [KD]
      position: [0.2896858204940182, 0.0, 0.1503410691764186]
                                   # m; ASSUMED working pose [0.29, 0, 0.15], solved to the earlier rounded r_G, r_B
                                   # (DERIVED, < 0.4 mm from it); the arm's own inertia ASSUMED negligible
  buoyant_volumes:
    - name: trim foam
      volume: 1.386e-3             # m^3; DERIVED: B - W = +1.0 N with the rest
      mass: 0.485                  # kg; ASSUMED density 350 kg/m^3
      position: [0.2248736831579563, 0.0, -0.12061430926268964]
                                   # m; ASSUMED [0.225, 0, -0.12], solved to the earlier rounded r_G, r_B (DERIVED,
                                   # < 0.7 mm from it); its own inertia ASSUMED negligible

added_mass:                        # [vB] (sign per Fossen); arm and foam contributions ASSUMED negligible
  X_udot: -6.36                    # kg; another copy of [vB] gives 6.3567
  Y_vdot: -7.12                    # kg; alternative copy 7.1206
  Z_wdot: -18.68                   # kg; alternative copy 18.6863
  K_pdot: -0.189                   # kg m^2; alternative copy 0.1858
  M_qdot: -0.135                   # kg m^2; alternative copy 0.1348
  N_rdot: -0.222                   # kg m^2; alternative copy 0.2215

linear_damping:                    # [vB]; arm and foam contributions ASSUMED negligible
  X_u: -13.7                       # N s/m
  Y_v: 0.0                         # N s/m; zero in [vB]
  Z_w: -33.0                       # N s/m
  K_p: 0.0                         # N m s/rad; zero in [vB]
  M_q: -0.8                        # N m s/rad
  N_r: 0.0                         # N m s/rad; zero in [vB]

quadratic_damping:                 # [vB]; arm and foam contributions ASSUMED negligible
  X_uu: -141.0                     # N s^2/m^2
  Y_vv: -217.0                     # N s^2/m^2
  Z_ww: -190.0                     # N s^2/m^2
  K_pp: -1.19                      # N m s^2/rad^2; 1.192 in another copy
  M_qq: -0.47                      # N m s^2/rad^2; one other copy gives 0.4
  N_rr: -1.5                       # N m s^2/rad^2

payload:                           # the object seized from the sea bed; its mass is an input of the unit (0 at start)
  grip_point: [0.45, 0.0, 0.30]    # m, FRD about O'; ASSUMED, about 0.32 m from the arm mount, forward and down
  density: 2700.0                  # kg/m^3; ASSUMED granite/rock sample: 1 kg weighs 6.18 N in water, 2.25 kg 13.91 N
