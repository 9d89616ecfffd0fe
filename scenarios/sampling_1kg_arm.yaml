# The sampling mission with the manipulator as a unit of its own (docs/manipulator.md): the Reach Alpha 5
# rides stowed flat under the bow, unfolds during the descent (45-57 s), reaches onto the 1 kg object on
# the sea bed in the pause (63-69 s), closes its jaws at t = 71 s, lifts it (73-77 s) and folds back into
# the stowed pose with the object as the retreat begins (78-90 s). The
# vehicle is the one without the arm; the arm's wrench and reflected inertia reach it as inputs. The
# controller is told nothing about the arm (it measures F_c only).
description: >
  Reference path -> adaptive controller (eqs 19-31) -> observer -> 8 thrusters -> vehicle without the arm
  <-> manipulator (Reach Alpha 5: servos, Newton-Euler dynamics on the moving vehicle, grasp) <- arm
  reference (stow, deploy, reach, grip at 71 s, lift, stow). The 1 kg object lies where the path's
  pick-up pose puts the jaw.
step: 0.01
stop: 140.0
algorithm:
  type: gauss-seidel
  order: [controller, allocation, thrusters, manipulator, vehicle, arm_reference, reference]
units:
  reference:
    builtin: reference
  controller:
    builtin: controller
    inputs: {F_c_*: 0.0}            # no umbilical cable: the measured cable force F_c is zero
  allocation:
    builtin: observer
  thrusters:
    builtin: thrusters
  vehicle:
    builtin: vehicle_no_arm
    parameters: {z_0: 2.0}          # starts at the path's upper starting point
    inputs: {F_c_*: 0.0, V_c_*: 0.0, payload_mass: 0.0}  # no cable, still water; the object is the arm's
  manipulator:
    builtin: manipulator
    parameters: {object_mass: 1.0}  # the object lies at its default NED position (object_x, _y, _z)
    inputs: {V_c_*: 0.0,            # still water
             q_set_*: 0.0, qd_set_*: 0.0, qdd_set_*: 0.0}  # unused: the servos drive the joints (joint_drive 0)
  arm_reference:
    builtin: arm_reference
connections:
  - reference.*_r -> controller.*_r
  - reference.*_r_dot -> controller.*_r_dot
  - reference.*_r_ddot -> controller.*_r_ddot
  - vehicle.* -> controller.*
  - controller.tau_d_* -> allocation.tau_d_*
  - allocation.n_ref_* -> thrusters.n_ref_*
  - thrusters.tau_* -> vehicle.tau_*
  - vehicle.* -> manipulator.*
  - arm_reference.* -> manipulator.*
  - manipulator.F_* -> vehicle.F_m_*
  - manipulator.M_m_* -> vehicle.M_m_*
output:
  record: [reference.*, controller.*, thrusters.f_*, thrusters.sat_*, thrusters.t_sat_*, vehicle.*, manipulator.*]
