# Vehicle alone: constant thrust, then the manipulator picks up a 1 kg object at t = 71 s.
# The default vehicle is the BlueROV2 Heavy with a Reach Alpha 5 arm (fmus/vehicle/bluerov2_heavy.yaml).
description: >
  Open-loop vehicle: 10 N forward and 2 N downward thrust from t = 0, a 1 kg payload (granite,
  2700 kg/m3) seized at the grip point at t = 71 s. Shows the stepwise change of mass, centre of
  gravity and buoyancy: the vehicle pitches bow down and sinks faster after the pick-up.
step: 0.01
stop: 100.0
units:
  vehicle:
    builtin: vehicle
    inputs:
      tau_*: 0.0         # no other thrust
      tau_X: 10.0        # N, forward
      tau_Z: 2.0         # N, downward
      F_c_*: 0.0         # no umbilical cable
      V_c_*: 0.0         # still water
      F_m_*: 0.0         # the arm lumped in (no arm unit)
      M_m_*: 0.0
events:
  - {at: 71.0, set: vehicle.payload_mass, value: 1.0}
output:
  record: [vehicle.*]
