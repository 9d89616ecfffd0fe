"""FMI parameters shared by the thruster bank, the observer and the allocator: geometry (eq 13),
propeller characteristic (eqs 14, 16), rpm limits and the driver model (eq 15 read as n = G(s) n_r,
docs/thrusters.md).

Defaults come from bluerov2_heavy_thrusters.yaml, so that a user can describe another vehicle by
thruster positions and directions alone.
"""
from dataclasses import replace

import numpy as np

from .thruster_bank import PropellerCharacteristic

AXES = "xyz"


def declare_geometry(slave, data):
    """Positions r[i,k] and thrust directions d[i,k] of every thruster, and the characteristic C."""
    for i, position in enumerate(data.positions, start=1):
        for k, value in enumerate(position):
            slave.parameter(f"r[{i},{k + 1}]", value, f"position of thruster {i}, {AXES[k]} about O' (FRD)", "m")
    for i, direction in enumerate(data.directions, start=1):
        for k, value in enumerate(direction):
            slave.parameter(f"d[{i},{k + 1}]", value,
                            f"thrust direction of thruster {i} for positive rpm, {AXES[k]} component", "1")
    slave.parameter("k_fwd", data.characteristic.k_fwd, "thrust coefficient for n >= 0: f = k_fwd n|n| (eq 16)",
                    "N/rpm2", min=0.0)
    slave.parameter("k_rev", data.characteristic.k_rev, "thrust coefficient for n < 0: f = k_rev n|n| (eq 16)",
                    "N/rpm2", min=0.0)


def declare_limits(slave, data):
    slave.parameter("n_max_fwd", data.max_rpm_fwd, "maximum forward speed of every thruster", "rpm", min=0.0)
    slave.parameter("n_max_rev", data.max_rpm_rev, "maximum reverse speed of every thruster (magnitude)", "rpm",
                    min=0.0)


def declare_driver(slave, data, whose="the drivers"):
    slave.parameter("driver_order", data.default_order,
                    f"order of {whose}' model G(s) (eq 15): 1 = 1/(T s + 1), 2 = wn^2/(s^2 + 2 zeta wn s + wn^2)",
                    kind=int, min=1, max=2)
    slave.parameter("T_driver", data.tau, f"time constant T of the first-order model of {whose}", "s", min=0.0)
    slave.parameter("omega_n", data.wn, f"natural frequency wn of the second-order model of {whose}", "rad/s",
                    min=0.0)
    slave.parameter("zeta", data.zeta, f"damping ratio of the second-order model of {whose}", "1", min=0.0)


def thruster_data(slave, data):
    """ThrusterData with every declared parameter of `slave` applied (undeclared ones keep `data`)."""
    par = slave.par
    count = len(data.positions)
    changes = {}
    if "r[1,1]" in par:
        changes["positions"] = np.array([[par[f"r[{i},{k}]"] for k in (1, 2, 3)] for i in range(1, count + 1)])
        changes["directions"] = np.array([[par[f"d[{i},{k}]"] for k in (1, 2, 3)] for i in range(1, count + 1)])
        changes["characteristic"] = PropellerCharacteristic(par["k_fwd"], par["k_rev"])
    if "n_max_fwd" in par:
        changes.update(max_rpm_fwd=par["n_max_fwd"], max_rpm_rev=par["n_max_rev"])
    if "driver_order" in par:
        changes.update(default_order=par["driver_order"], tau=par["T_driver"], wn=par["omega_n"],
                       zeta=par["zeta"])
    return replace(data, **changes)
