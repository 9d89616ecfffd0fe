# The Reach Alpha arm of the Hinsdale wave-lab trials (Aug 2023) on its BlueROV2, as that work modelled it:
# data set hkolano/UVMS-SysID-with-EAs (MIT licence), extracted at /work/data. Every number carries its
# source (file:line) or a DERIVED / ASSUMED label; the layout and the frames are alpha5.yaml's
# (docs/manipulator.md, "The Hinsdale arm").
#
# Sources:
#   [HW]  urdf/blue_rov_hardware.urdf (the hardware model; urdf/blue_rov_hardware_fixedjaw.urdf differs only
#         in the jaw joint's type, line 276, so both give the same numbers here)
#   [MA]  src/julia-sim/ConfigFiles/MagicNumAlpha.jl (link masses, volumes, centres of mass and buoyancy)
#   alpha5.yaml's tags for what the Hinsdale files do not give.
#
# Frames. Their URDF's link frames ARE the project's link frames here: P_0 = their r5m_base_link,
# P_1 = r5m_shoulder_link, P_2 = r5m_upper_arm_link, P_3 = r5m_forearm_link, P_4 = r5m_wrist_link, because
# the DH rows below are their joint origins rewritten (Ry(b) Rx(pi/2) = Rx(pi/2) Rz(-b), Rz(b) Rx(pi) =
# Rx(pi) Rz(-b)), so their centres of mass and buoyancy, given in those link frames, are taken as they
# are. Their URDF's joint angles are q_1 - pi, q_2, q_3, q_4 (q: axis_e, axis_d, axis_c, axis_b as
# recorded); the pi is offset_1 (their joint r5m_joint5 dropped the Reach URDF's Rz(pi), [HW] line 127).
# Their 1.57075 and 3.1415 ([HW] lines 162, 203, 237) are read as pi/2 and pi (4.6e-5 and 9.3e-5 rad:
# under 0.03 mm at the jaw). tests/manipulator/test_hinsdale_arm.py checks every link's centre of mass
# through their URDF chain against this chain.

dh:                                         # standard DH; m, rad
  d: [0.046, 0.0, 0.0, -0.190]              # [HW] 162 (joint4 z 0.046); [MA] 18 jaw_wrt_wrist z -0.190 = [HW] 280
  a: [0.020, 0.150, 0.020, 0.0]             # [HW] 162 (joint4 x 0.020), 203 (joint3 x 0.15), 237 (joint2 x 0.020)
  alpha: [1.5707963267948966, 3.141592653589793, -1.5707963267948966, 1.5707963267948966]
                                            # [HW] 162 roll 1.57075, 203 roll 3.1415, 237 roll -1.57075; alpha_4
                                            # ASSUMED as alpha5.yaml (the jaw frame's orientation only)
  offset: [3.141592653589793, -1.3, -1.3, 0.0]
                                            # DERIVED: pi ([HW] 126-127), -1.3 ([HW] 162 pitch 1.3, 203 yaw 1.3), 0
  tool_offset: -1.5707963267948966          # ASSUMED as alpha5.yaml ([KD] row 5)

joints:                                     # E, D, C, B (their r5m_joint5, 4, 3, 2)
  names: [E, D, C, B]
  lower: [0.0, 0.0, 0.0, 0.0]               # rad [HW] 129, 165, 205, 239 (as recorded: see the frames above)
  upper: [6.2, 3.5, 3.5, 6.0]               # rad [HW] 129, 165, 205, 239
  rate_limit: 0.5                           # rad/s [HW] 129, 165, 205 (joint B: 1.0, [HW] 239; one value here)
  torque_limit: 9.0                         # N m [HW] 129, 165, 205 (joint B: 5.0, [HW] 239; one value here)

servo:                                      # alpha5.yaml's (ASSUMED); unused with the prescribed drive
  position_gain: 4.0
  velocity_time_constant: 0.05
  substeps: 5

links:                                      # 0 armbase, 1 shoulder, 2 upperarm, 3 elbow, 4 wrist + jaw (lumped)
  # Masses: [MA] 33-38, their dry masses (the URDF's inertial masses are "Actual + added" [HW] 114-117 etc.;
  # the project adds its own added mass). Link 4 = wrist 0.333 + jaw 0.05 ([MA] 36, 38).
  mass: [0.341, 0.194, 0.429, 0.115, 0.383]
  # Centres of mass in the link frames: [MA] 17, 12, 13, 14; link 4 the mass-weighted centre of the wrist's
  # (0, 0, -0.098) [MA] 15 and the jaw's, at the jaw frame's origin (0, 0, -0.190) of the wrist frame
  # ([MA] 16, 18): DERIVED z = -(0.333 * 0.098 + 0.05 * 0.190) / 0.383. (Their URDF puts the wrist's at
  # (0, 0.003, -0.098), [HW] 262; [MA]'s are their gravity model's.)
  com: [[-0.075, -0.006, -0.003], [0.005, -0.001, 0.016], [0.073, 0.0, 0.0], [0.017, -0.026, -0.002],
        [0.0, 0.0, -0.11001044386422977]]
  # Volumes: [MA] 21-26 (litres); link 4 = wrist 0.155 + jaw 0.02 L ([MA] 24, 26).
  volume: [0.202e-3, 0.018e-3, 0.203e-3, 0.025e-3, 0.175e-3]
  # Centres of buoyancy: [MA] 3, 4, 5; link 4 volume-weighted from the wrist's (0, 0, -0.098) [MA] 6 and the
  # jaw's (0, 0, -0.190) ([MA] 7, 18): DERIVED z = -(0.155 * 0.098 + 0.02 * 0.190) / 0.175. Link 0: [MA]
  # gives none (its line 9 sets com_vec_dict["armbase"] under the centres of buoyancy, the same vector as
  # its centre of mass, line 17): ASSUMED its centre of mass.
  cob: [[-0.075, -0.006, -0.003], [-0.001, -0.003, 0.032], [0.073, 0.0, -0.002], [0.003, 0.001, -0.017],
        [0.0, 0.0, -0.10851428571428572]]
  # Cylinders (inertia, added mass, drag), alpha5.yaml's segments on this geometry: base housing 0.150 m
  # back from joint E ([HW] 109-111); E to D (a_1, d_1); D to C (a_2); elbow housing as alpha5.yaml; the
  # forearm with the jaws to the jaw frame (d_4).
  cylinder_start: [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.020, 0.0, 0.0], [0.0, 0.0, -0.033]]
  cylinder_end: [[-0.150, 0.0, 0.0], [0.020, 0.0, 0.046], [0.150, 0.0, 0.0], [0.020, -0.033, 0.0], [0.0, 0.0, -0.190]]
  diameter: 0.040                           # m, [HW] collision radius 0.020 (lines 109, 145, 181, ...)

hydrodynamics:                              # alpha5.yaml's (DNV, Sarpkaya & Isaacson)
  added_mass_coefficient: 1.0
  drag_coefficient: 1.2
  strips: 4

object:                                     # alpha5.yaml's; no object in the Hinsdale trials
  added_mass_coefficient: 0.5
  drag_coefficient: 0.47

mount:                                      # frame 0 (their r5m_base_link) on the vehicle, FRD about O'
  # O' = the origin of their vehicle_frame (FLU, z up; its inertial origin is 0.02 m below, [HW] 41).
  # [HW] 89-94: arm_to_vehicle xyz (0.25, -0.10965, 0.005), rpy 0. FLU -> FRD is Rx(pi): the position
  # becomes (0.25, 0.10965, -0.005) and the rotation Rx(pi) I = Rx(pi): z_0 points up, the arm stands
  # upright at the front starboard corner.
  r: [0.25, 0.10965, -0.005]
  rpy: [3.141592653589793, 0.0, 0.0]

grasp:
  tolerance: 0.02                           # alpha5.yaml's (ASSUMED)
rated_lift_full_reach: 2.0                  # alpha5.yaml's ([RA5001], secondary)
