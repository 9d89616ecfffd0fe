# The `bluerov2` preset of the navigation unit: the sensors of a BlueROV2 Heavy with a Water Linked DVL A50,
# a Blue Robotics Bar30 depth sensor and ArduSub's attitude/rate estimate (IMU + EKF). See docs/navigation.md.
#
# Source tags:
#   [A50]    Water Linked, DVL A50 product documentation: "Key specifications" (waterlinked.github.io/docs/dvl/
#            dvl-a50/: 4-26 Hz ping rate, altitude dependent; +-0.1 cm/s long-term accuracy) and "Range mode"
#            (docs.waterlinked.com/dvl/range-mode/: update rate 15 Hz at 0.05-0.6 m altitude, 10 Hz at 0.3-3.0 m).
#   [A50p]   Water Linked, DVL protocol (waterlinked.github.io/dvl/dvl-protocol/): every report carries its
#            time of validity and time of transmission; no latency figure is given.
#   [Bar30]  Blue Robotics, Bar30 High-Resolution 300m Depth/Pressure Sensor, product page and
#            github.com/bluerobotics/bar30-pressure-sensor (MS5837-30BA): 0.2 mbar resolution = 2 mm of water.
#   [Sub]    ArduPilot, ArduSub/ArduSub.cpp: read_AHRS and the INS update are FAST_TASKs of the main loop;
#            update_altitude ("read baro and rangefinder altitude at 10hz") is scheduled at 10 Hz.
#            ArduSub/config.h: MAIN_LOOP_RATE 400 ("run at 400Hz on all systems").
#   [issue]  The BlueROV2-class 1-sigma noise levels given in the issue that asked for this unit.
# ASSUMED = a choice without a source, with its reason.
#
# Units: rate Hz (0 = every communication step), latency s, sigma/bias/quant in the unit of the variable
# (m, rad, m/s, rad/s). Biases are 0: a user sets them. Every number here can be overridden by setting the
# parameter of the same name explicitly (rate_<group>, latency_<group>, latency, sigma_<v>, bias_<v>, quant_<v>).

latency: 0.0                  # s; global transport delay; ASSUMED 0: the scenarios sweep it

groups:
  position:                   # x, y: DVL/INS dead reckoning
    rate: 10.0                # Hz; ASSUMED: a new fix per DVL velocity report (10 Hz at 0.3-3.0 m altitude [A50])
    latency: 0.0              # s; no source gives one [A50p]
  depth:                      # z: Bar30 pressure sensor
    rate: 10.0                # Hz; ArduSub reads the depth sensor in update_altitude at 10 Hz [Sub]
    latency: 0.0              # s; no source gives one
  attitude:                   # phi, theta, psi: AHRS (ArduSub EKF)
    rate: 400.0               # Hz; read_AHRS runs every main loop, MAIN_LOOP_RATE 400 Hz [Sub]
    latency: 0.0              # s; no source gives one
  velocity:                   # u, v, w: DVL A50 bottom track
    rate: 10.0                # Hz; range mode 1, 0.3-3.0 m altitude: 10 Hz (15 Hz below 0.6 m) [A50]
    latency: 0.0              # s; no figure given (time of validity is reported per message) [A50p]
  rates:                      # p, q, r: gyro of the flight controller's IMU
    rate: 400.0               # Hz; the INS update runs every main loop, MAIN_LOOP_RATE 400 Hz [Sub]
    latency: 0.0              # s; no source gives one

variables:
  x:
    sigma: 0.005              # m; 5 mm horizontal position [issue]; ASSUMED: no datasheet gives a fix noise
    bias: 0.0                 # m; 0 by default: a user sets it
    quant: 0.0                # m; no resolution given
  y:
    sigma: 0.005              # m; as x [issue]
    bias: 0.0                 # m; 0 by default: a user sets it
    quant: 0.0                # m; no resolution given
  z:
    sigma: 0.002              # m; 2 mm depth [issue], the Bar30 resolution [Bar30]
    bias: 0.0                 # m; 0 by default: a user sets it
    quant: 0.002              # m; Bar30 depth resolution 2 mm (0.2 mbar) [Bar30]
  phi:
    sigma: 0.0008726646259971648  # rad; 0.05 deg roll [issue]; ASSUMED: no attitude-accuracy datasheet for the IMU
    bias: 0.0                 # rad; 0 by default: a user sets it
    quant: 0.0                # rad; no resolution given
  theta:
    sigma: 0.0008726646259971648  # rad; 0.05 deg pitch [issue]; ASSUMED as phi
    bias: 0.0                 # rad; 0 by default: a user sets it
    quant: 0.0                # rad; no resolution given
  psi:
    sigma: 0.0017453292519943296  # rad; 0.1 deg yaw [issue]; ASSUMED as phi
    bias: 0.0                 # rad; 0 by default: a user sets it
    quant: 0.0                # rad; no resolution given
  u:
    sigma: 0.005              # m/s; 5 mm/s per report [issue]; ASSUMED: [A50] gives only the long-term
                              # accuracy (+-0.1 cm/s, a bound on the mean error), not the noise of one report
    bias: 0.0                 # m/s; 0 by default: a user sets it (the +-0.1 cm/s of [A50] is a bound for it)
    quant: 0.0                # m/s; no resolution given
  v:
    sigma: 0.005              # m/s; as u [issue]
    bias: 0.0                 # m/s; 0 by default: a user sets it
    quant: 0.0                # m/s; as u
  w:
    sigma: 0.005              # m/s; as u [issue]
    bias: 0.0                 # m/s; 0 by default: a user sets it
    quant: 0.0                # m/s; as u
  p:
    sigma: 0.005              # rad/s; 0.005 rad/s angular rate [issue]; ASSUMED: no gyro datasheet consulted
    bias: 0.0                 # rad/s; 0 by default: a user sets it
    quant: 0.0                # rad/s; no resolution given
  q:
    sigma: 0.005              # rad/s; as p [issue]
    bias: 0.0                 # rad/s; 0 by default: a user sets it
    quant: 0.0                # rad/s; no resolution given
  r:
    sigma: 0.005              # rad/s; as p [issue]
    bias: 0.0                 # rad/s; 0 by default: a user sets it
    quant: 0.0                # rad/s; no resolution given
