"""The mission's analysis as an observer of a run: at the end it computes the metrics of the recorded
columns (metrics.py), with the pick-ups recognised from the system's events, into the result and the
sidecar's summary; `run_mission` runs a system with it."""
from cosim.observers.observer import Observer
from cosim.runner import run_system
from cosim.system import TICKS_PER_SECOND
from fmus.common.thruster_bank import PropellerCharacteristic

from . import metrics
from .pickup import pickup_times


class MissionMetrics(Observer):
    """Reads the rows of `recorder` (a CsvRecorder of the same run) when the run ends."""

    def __init__(self, recorder):
        self.recorder = recorder
        self.vehicle = None
        self.thrust_limits = {}

    def simulation_initialized(self, execution, time):
        self.vehicle = vehicle_mass_properties(execution.system.units)    # the units live until the end
        self.thrust_limits = thrust_limits(execution.system.units)

    def simulation_ended(self, execution, result):
        pickups = pickup_times(execution.system.events, TICKS_PER_SECOND)
        result.metrics = metrics.compute(self.recorder.columns, self.recorder.rows, pickups, self.vehicle,
                                         self.thrust_limits, None if result.complete else result.simulated)
        result.summary["metrics"] = result.metrics


VEHICLE_MASS = ("m", "x_G", "y_G", "z_G")


def vehicle_mass_properties(units):
    """(m, r_G) of the one unit with an arm's wrench input and the vehicle's mass parameters, or None."""
    found = [unit for unit in units.values() if "F_m_X" in unit.variables
             and all(n in unit.variables and unit.variables[n].causality == "parameter" for n in VEHICLE_MASS)]
    if len(found) != 1:
        return None
    m, *r_G = found[0].get_real([found[0].variables[n].vr for n in VEHICLE_MASS])
    return float(m), r_G


def run_mission(system, output, progress=False, real_time=False, timing=True):
    """run_system with the mission's metrics (result.metrics, the summary the CLI prints)."""
    return run_system(system, output, analyses=[MissionMetrics], progress=progress, real_time=real_time,
                      timing=timing)


THRUST_LIMITS = ("k_fwd", "k_rev", "n_max_fwd", "n_max_rev")


def thrust_limits(units):
    """{unit name: (forward, reverse) thrust limit in N, C(n) of eq (16) at its rpm limits} of every unit
    with thrust outputs `f_i` that declares the characteristic and the rpm limits as parameters (ours)."""
    found = {}
    for name, unit in units.items():
        if "f_1" in unit.variables and all(n in unit.variables and unit.variables[n].causality == "parameter"
                                           for n in THRUST_LIMITS):
            k_fwd, k_rev, n_fwd, n_rev = unit.get_real([unit.variables[n].vr for n in THRUST_LIMITS])
            found[name] = PropellerCharacteristic(k_fwd, k_rev).limits(n_fwd, n_rev)
    return found
