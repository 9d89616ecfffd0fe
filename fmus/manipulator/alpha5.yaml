# Reach Alpha 5 (4 revolute joints E, D, C, B and a jaw A) mounted under the front of the BlueROV2 Heavy.
#
# Source tags (published sources; every number carries its tag or a DERIVED / ASSUMED label):
#   [KD]    Reach Robotics, "Reach Alpha MKII Kinematic and Dynamic Properties", v7, Aug 2022, Tables 1-4.
#   [URDF]  Reach-Robotics/reach_robotics_sdk, ROS2/reach_alpha_description/urdf/alpha_5.urdf.xacro and
#           urdf/end_effectors/standard_jaws.urdf.xacro (joint axes, origins, limits, collision cylinders).
#   [UVMS]  edxmorgan/uvms-simulator description/xacro/urdf.xacro: base_T0 of the arm on a BlueROV2 Heavy.
#   [RA5001] Reach Alpha 5 datasheet RA-5001 (SECONDARY: quoted by a third party, not seen).
#   [DNV]   DNV-RP-C205, Environmental conditions and environmental loads (2010), sec. 6.7 and Table D-1/D-2:
#           Morison's equation, added-mass coefficient of a circular cylinder C_A = 1.0 and of a sphere 0.5.
#   [Sarp]  Sarpkaya & Isaacson, Mechanics of Wave Forces on Offshore Structures (1981), ch. 3: the drag
#           coefficient of a smooth circular cylinder in the subcritical range, C_D ~ 1.0-1.2.
#   [Hoer]  Hoerner, Fluid-Dynamic Drag (1965), ch. 3: a sphere below the drag crisis, C_D ~ 0.47.
#
# Frames (docs/manipulator.md): the arm's base frame 0 is [KD]'s DH frame 0 (= [URDF] base_link); DH rows
# are standard (Rz(theta) Tz(d) Tx(a) Rx(alpha)) with theta_i = q_i + offset_i, q_1..q_4 the joints
# E, D, C, B with the [URDF]'s zero and sign. Link i (i = 1..4) is described in its "proximal" frame,
# frame i-1 turned by theta_i about its z (the joint's axis): [KD]'s inertial frames of its Fig. 7 read
# this way put every centre of mass inside its link (docs/manipulator.md, "Data").

dh:                                         # [KD] Table 1, standard DH; m, rad
  d: [0.0462, 0.0, 0.0, -0.180]
  a: [0.020, 0.1507, 0.020, 0.0]            # a_2 = sqrt(0.040^2 + 0.1453^2) [KD]
  alpha: [1.5707963267948966, 3.141592653589793, -1.5707963267948966, 1.5707963267948966]
  offset: [3.141592653589793, -1.3021582029078473, -1.3021582029078473, 1.5707963267948966]
                                            # [KD]: pi, thc - pi/2, thc - pi/2, pi/2, thc = atan(40/145.3)
  tool_offset: -1.5707963267948966          # [KD] row 5: a fixed turn of the jaw frame about z_4 (d = a = 0)
                                            # the jaw centre is the DH frame-4 origin, 0.180 m down the forearm

joints:                                     # E, D, C, B
  names: [E, D, C, B]
  lower: [0.0, 0.0, 0.0, 0.0]               # rad [URDF]
  upper: [6.3, 3.8, 3.5, 6.2]               # rad [URDF]
  rate_limit: 0.5                           # rad/s, every joint [URDF] `velocity`
  torque_limit: 9.0                         # N m, every joint [URDF] `effort`

servo:                                      # joint position servo (docs/manipulator.md, "Servos"); ASSUMED values
  position_gain: 4.0                        # 1/s, K_p of the saturated position loop qd_c = sat(K_p (q_ref - q))
  velocity_time_constant: 0.05              # s, T_v of the velocity loop qdd = (qd_c - qd) / T_v
  substeps: 5                               # RK4 sub-steps of the servo per communication step

links:                                      # link 0 (base, fixed to the vehicle) .. link 4 (wrist and closed jaws)
  mass: [0.234, 0.161, 0.380, 0.142, 0.355]                 # kg [KD] Table 2
  com: [[-0.052425, -0.007120, -0.000037], [0.007746, 0.000112, 0.025038], [0.073563, -0.000091, -0.000734],
        [0.011188, -0.016660, 0.000148], [-0.000030, -0.001482, -0.100881]]   # m [KD] Table 2
  volume: [0.157e-3, 0.032e-3, 0.218e-3, 0.032e-3, 0.134e-3]  # m^3 [KD] Table 3
  cob: [[-0.053, -0.003, -0.001], [0.002, -0.004, 0.031], [0.076, 0.000, -0.001], [0.002, -0.004, 0.029],
        [0.000, 0.000, -0.097]]                              # m [KD] Table 3
  # Each link as a circular cylinder between two points of its frame, for its own inertia (a solid cylinder
  # of the link's mass about its centre of mass: [KD]'s inertia tensors are not in the case-study data,
  # ASSUMED) and for Morison's added mass and drag. Diameter 0.040 m: the [URDF] collision cylinders'
  # radius 0.020. The segments follow the chain: base housing 0.150 m back from joint E [URDF]; E to D
  # (a_1, d_1); D to C (a_2) [KD]; the elbow housing 0.033 m [URDF]; the forearm with the jaws to the jaw
  # centre (d_4) [KD].
  cylinder_start: [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.020, 0.0, 0.0], [0.0, 0.0, -0.033]]
  cylinder_end: [[-0.150, 0.0, 0.0], [0.020, 0.0, 0.0462], [0.1507, 0.0, 0.0], [0.020, -0.033, 0.0], [0.0, 0.0, -0.180]]
  diameter: 0.040                           # m [URDF]

hydrodynamics:
  added_mass_coefficient: 1.0               # C_A of a circular cylinder, normal to its axis [DNV] Table D-1
  drag_coefficient: 1.2                     # C_D normal to the axis, smooth cylinder, subcritical Re [Sarp]
  strips: 4                                 # strips per link for the drag integral (midpoint rule)

object:                                     # the object on the sea bed, a sphere (its inertia, added mass, drag)
  added_mass_coefficient: 0.5               # sphere [DNV] Table D-2
  drag_coefficient: 0.47                    # sphere below the drag crisis [Hoer]

mount:                                      # the arm's base frame 0 on the vehicle, FRD about O'
  r: [0.19, 0.0, 0.12]                      # m [UVMS] base_T0 xyz (0.19, 0, -0.12) in its z-up base frame
  rpy: [0.0, 0.0, 0.0]                      # rad: [UVMS] base_T0 rpy (pi, 0, 0) in its z-up (FLU) base frame,
                                            # composed with FLU -> FRD = Rx(pi): Rx(pi) Rx(pi) = I, frame 0 is
                                            # aligned with FRD (z_0 down: the arm hangs under the hull, inverted)

grasp:
  tolerance: 0.02                           # m, jaw centre to object centre at which closing the jaws holds it
                                            # ASSUMED: about half the standard jaws' opening
rated_lift_full_reach: 2.0                  # kg [RA5001] (SECONDARY)
