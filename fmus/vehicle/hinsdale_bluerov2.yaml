# The BlueROV2 (heavy configuration, no arm) as configured for the Hinsdale pool trials of August 2023: the
# vehicle of the data set hkolano/UVMS-SysID-with-EAs (MIT licence), built from its parts. The Reach Alpha 5 is
# NOT in this file: it is the manipulator unit's (their 'armbase' mass, src/julia-sim/ConfigFiles/MagicNumAlpha.jl,
# belongs to the arm's data). Use it as `units: {vehicle: {builtin: vehicle_no_arm, data: ../fmus/vehicle/
# hinsdale_bluerov2.yaml}}` (docs/scenario.md) or `python -m cosim info vehicle_no_arm --data THIS_FILE`.
#
# Sources (paths in that repository; the numbers are theirs, cited by file and line; their code is not copied):
#   [HW]   src/julia-sim/ConfigFiles/MagicNumBlueROVHardware.jl ("Modifications and additions for the Hinsdale
#          trials Aug 2023"; it redefines every dictionary of MagicNumBlueROV.jl, so nothing of that file is left)
#   [C]    src/julia-sim/ConfigFiles/ConstMagicNums.jl
#   [URDF] urdf/blue_rov_hardware.urdf (link vehicle_frame)
# ASSUMED = our choice where their files say nothing; DERIVED = computed by us from their numbers.
#
# Their frames: earth z up, body FLU (x forward, y left, z up), origin the vehicle_frame link. `frame: FLU`
# below keeps their positions as they wrote them; the loader turns them into our FRD as (x, -y, -z). O' is
# their body origin, where their com_vec_dict["vehicle"] puts the vehicle's centre of gravity.
#
# How their entries are read. Their grav_mag_dict and buoyancy_mag_dict hold FORCE magnitudes in N, each
# applied at its part's point: "vehicle" as mass * 9.81 ([HW]:12, 21), the extras as plain numbers marked
# "water weight" ([HW]:28-32) and the foams as buoyancy ([HW]:36-40). The extras are therefore read as weights
# in water, N (weight minus their own buoyancy), not kg: 3.24 N is a plausible pair of BlueROV2 ballast
# weights, 3.24 kg would sink the vehicle. Their code gives the extras and foams no mass (forces only); our
# model needs a mass and a volume for each part, so each is split by an ASSUMED density. The split changes
# only mass and inertia: the net force (m g - rho g V) and its moment at the part's point are exactly theirs.
# The foams' buoyancy_mag is read as their net lift (they carry no weight in their code): net_buoyancy.
# Lumped (python -m cosim info vehicle_no_arm --data fmus/vehicle/hinsdale_bluerov2.yaml), FRD about O':
# m = 15.153 kg (their measured 14.24 kg, [URDF]:38, is 0.9 kg less: the ASSUMED densities, or extras not all
# in their 14.24), V = 0.016045 m^3, W - W_w = -8.277 N (light: their arm, about 8.3 N heavy in water, balances
# it), r_G = [-0.0105, -0.0047, 0.0047] m, r_B = [0.0041, -0.0003, -0.0200] m, I_O: Ix 0.2665, Iy 0.4184,
# Iz 0.4732, Ixy 0.0142, Ixz -0.0137, Iyz -0.0055 kg m^2.

environment:
  g: 9.81                          # m/s^2; the 9.81 of every force of [HW] (e.g. [HW]:12, 21) and MagicNumAlpha.jl:27
  rho: 997.0                       # kg/m^3; [C]:4 "rho = 997 # kg/m^3 (density of the water)"

parts:
  frame: FLU                       # their body frame; positions and inertia converted to FRD by the loader
  rigid_body:
    name: BlueROV2 (Hinsdale, bare vehicle)
    mass: 13.17                    # kg; [HW]:21 grav_mag_dict["vehicle"] = 13.17*9.81 "(weight * gravity)"
    buoyancy: 128.33442            # N; [HW]:12 buoyancy_mag_dict["vehicle"] = 13.082*9.81 (= 128.33442 N; the
                                   # "exactly even" 13.17*9.81 of [HW]:11 is commented out). V = 13.082/997 m^3
    r_G: [0.0, 0.0, 0.0]           # m (FLU); [HW]:19 com_vec_dict["vehicle"] (the [-0.012, 0, 0] of [HW]:18 is commented out)
    r_B: [0.0074, 0.0, 0.02]       # m (FLU); [HW]:8 cob_vec_dict["vehicle"], "for pitch = .025 (average for imu data)"
    inertia: {about: G, Ix: 0.228, Iy: 0.381, Iz: 0.4185, Ixy: 0.0, Ixz: 0.0, Iyz: 0.0}
                                   # kg m^2; [URDF]:48, the one inertia line their URDF leaves uncommented (lines 42,
                                   # 44, 46 and the box estimates of [HW]:56-92 are commented out). It belongs to the
                                   # URDF's 25.14 kg link ([URDF]:40: 14.24 kg measured hardware minus the arm, plus
                                   # 10.9 kg average added mass, [URDF]:37-39), so it includes their rotational added
                                   # inertia: the rotational added mass below is zero. Taken about G = O'; the URDF puts
                                   # that link's inertial origin 0.02 m below ([URDF]:41, xyz 0 0 -.02), which their
                                   # gravity (com at 0, [HW]:19) does not use (about O' it would add 25.14 * 0.02^2 =
                                   # 0.010 kg m^2 to Ix and Iy).
  point_masses:                    # their vehicle_extras_list, [HW]:27; positions "# guess" in their file
    - name: weightCA               # counter-arm weight
      water_weight: 3.24           # N; [HW]:28 "water weight"
      density: 11340.0             # kg/m^3; ASSUMED lead (BlueROV2 ballast weights)
      position: [-0.20, 0.165, -0.075]         # m (FLU); [HW]:42
    - name: weightBL               # weight bottom-left
      water_weight: 1.62           # N; [HW]:29
      density: 11340.0             # ASSUMED lead
      position: [-0.0975, 0.1275, -0.1325]     # m (FLU); [HW]:43
    - name: weightBR               # weight bottom-right
      water_weight: 1.62           # N; [HW]:30
      density: 11340.0             # ASSUMED lead
      position: [-0.0975, -0.1275, -0.1325]    # m (FLU); [HW]:44
    - name: dvl
      water_weight: 0.69           # N; [HW]:31
      density: 2000.0              # kg/m^3; ASSUMED (a DVL's housing and electronics)
      position: [-0.1887, 0.0439, -0.0595]     # m (FLU); [HW]:45 [-.1887, .0439, -.1095+0.05]
    - name: dvlbracket
      water_weight: 1.01           # N; [HW]:32
      density: 2700.0              # kg/m^3; ASSUMED aluminium
      position: [-0.1542, 0.0439, -0.0795]     # m (FLU); [HW]:46 [-.1887+.0345, .0439, -.1295+.05]
  buoyant_volumes:
    - name: foamL
      net_buoyancy: 8.46           # N; [HW]:39 (the later assignment: 8.66 of [HW]:33 is commented out, 8.2 of
                                   # [HW]:36 overwritten), "resting roll = 0.682"
      density: 350.0               # kg/m^3; ASSUMED, as the foam of bluerov2_heavy.yaml
      position: [0.0, 0.11, 0.027]             # m (FLU); [HW]:47 cob_vec_dict["foamL"] "guess"
    - name: foamR
      net_buoyancy: 8.86           # N; [HW]:40 8.66+.2 (overwrites the 9.12 of [HW]:37)
      density: 350.0               # ASSUMED
      position: [0.0, -0.11, 0.027]            # m (FLU); [HW]:48

added_mass:                        # [URDF]:39 comment "Actual = 10 kg (5.5 x, 12.7 y, 14.57 z (avg 10.9))": the
                                   # translational added masses; their simulation uses the average 10.9 kg in all
                                   # three directions (the URDF's 25.14 kg = 14.24 + 10.9, [URDF]:38-40).
                                   # Rotational: zero, in the URDF's inertia already (above). Diagonal: the same in FLU and FRD.
  X_udot: -5.5                     # kg
  Y_vdot: -12.7                    # kg
  Z_wdot: -14.57                   # kg
  K_pdot: 0.0
  M_qdot: 0.0
  N_rdot: 0.0

# Damping, [HW]:51-54: d_lin_coeffs = [4.03, 6.22, 5.18, d_lin_angular, d_lin_angular, d_lin_angular],
# d_lin_angular = .07; d_nonlin_coeffs = [18.18, 21.66, 36.99, d_nonlin_angular x 3], d_nonlin_angular = 1.55.
# Read AS THEIR FILE NAMES THEM: the three linear (surge, sway, heave) coefficients first, then the three
# angular ones (roll, pitch, yaw). Their code applies the vectors to the velocity ordered [angular; linear]
# (RigidBodyDynamics' twist), i.e. 4.03 etc. to the rates; a feasibility trial on the Hinsdale pool data found
# the reading by name fits the measured motion far better, so that is the one here. Diagonal: the same in FLU
# and FRD. Fossen signs (negative), as bluerov2_heavy.yaml.
linear_damping:
  X_u: -4.03                       # N s/m; [HW]:53
  Y_v: -6.22                       # N s/m; [HW]:53
  Z_w: -5.18                       # N s/m; [HW]:53
  K_p: -0.07                       # N m s/rad; [HW]:51
  M_q: -0.07                       # N m s/rad; [HW]:51
  N_r: -0.07                       # N m s/rad; [HW]:51

quadratic_damping:
  X_uu: -18.18                     # N s^2/m^2; [HW]:54
  Y_vv: -21.66                     # N s^2/m^2; [HW]:54
  Z_ww: -36.99                     # N s^2/m^2; [HW]:54
  K_pp: -1.55                      # N m s^2/rad^2; [HW]:52
  M_qq: -1.55                      # N m s^2/rad^2; [HW]:52
  N_rr: -1.55                      # N m s^2/rad^2; [HW]:52

payload:                           # not in their files: the defaults of bluerov2_heavy.yaml
  grip_point: [0.45, 0.0, 0.30]    # m, FRD about O'; ASSUMED
  density: 2700.0                  # kg/m^3; ASSUMED rock
