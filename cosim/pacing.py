"""Real-time pacing of the master (hardware in the loop) and its statistics (docs/realtime.md).

Step k of a paced run starts at its absolute deadline t0 + k h on the monotonic clock (perf_counter);
the run ends at t0 + N h. The first step (k = 0) is the start-up step: it runs as soon as the units
are initialised, untimed, since units do one-off work in it (our units load their compiled kernels,
a served unit's first step may take seconds); the clock starts at its end, t0 + h. Before a deadline
the pacer sleeps until `spin` seconds before it, then spins on the clock, since a sleep wakes up late
by a scheduler tick or more. A step that starts late is not moved: the next deadline stays where it
was, so lateness never accumulates and the loop catches up as soon as the steps are fast enough again.
A step that starts more than `resync_steps` steps late (a stall of the master: a page fault, a loaded
machine, a debugger) re-synchronises the clock instead: its deadline becomes the moment it starts and
the missed time is dropped (counted), so that a stall never turns into a burst of catch-up steps, which
would starve a device on its own clock (a DCP slave in SRT sends one output per period).

Per step the pacer records its lateness (when its work started, after its deadline), its compute time
(the manipulators, the algorithm and the observers of the step), and whether it overran (its work
ended after the next step's deadline). The execution owns the pacer (execution.py); `RealTimeStats`,
an observer (cosim/observers/real_time.py), puts the statistics into the run's summary and the sidecar,
and `describe` words them.
"""
import time
from dataclasses import dataclass

import numpy as np

from .errors import CosimError

OVERRUN_POLICIES = ("continue", "stop")


@dataclass(frozen=True)
class RealTime:
    """How a run is paced. `overrun`: "continue" counts the steps that miss their deadline (soft real
    time), "stop" ends the run at the first one with a CosimError (hard). `spin`: s before each
    deadline at which the pacer stops sleeping and spins on the clock. `resync_steps`: a step that starts
    more than that many steps late re-synchronises the clock (the missed time is dropped)."""
    overrun: str = "continue"
    spin: float = 0.001
    resync_steps: int = 2

    def __post_init__(self):
        if self.overrun not in OVERRUN_POLICIES:
            raise CosimError(f"unknown overrun policy {self.overrun!r}",
                             hint="the policies are 'continue' (count the overruns) and 'stop' (end the run)")
        if not (isinstance(self.spin, (int, float)) and 0 <= self.spin < 1):
            raise CosimError(f"the spin before each deadline must be a number of seconds in [0, 1), "
                             f"not {self.spin!r}")
        if not (isinstance(self.resync_steps, int) and self.resync_steps >= 1):
            raise CosimError(f"resync_steps must be a whole number of steps >= 1, not {self.resync_steps!r}")


class Pacer:
    """Deadlines t0 + k h for `steps` steps of `step` s, under the policy of `config` (a RealTime).

    `lateness` and `compute` (s) hold the steps done so far (`done` of them; step 0, the start-up
    step, has no deadline), `overruns` counts the overruns, `t0` is the clock's origin of the
    deadlines (one step before the end of step 0, moved by every re-synchronisation), `origin` its first
    value, `resyncs` and `dropped` the re-synchronisations and the time they dropped (s), and `last` the
    clock at the end of the run.
    """

    def __init__(self, config, step, steps):
        self.config = config
        self.step = step
        self.lateness = np.zeros(steps)
        self.compute = np.zeros(steps)
        self.done = 0
        self.overruns = 0
        self.resyncs = 0
        self.dropped = 0.0
        self.t0 = self.origin = self.last = None
        self._started = None

    def deadline(self, k):
        return self.t0 + k * self.step

    def begin(self):
        """Wait for the deadline of the next step (the start-up step starts now) and note its lateness."""
        k = self.done
        if k == 0:
            self._started = time.perf_counter()
        else:
            self._started = self._wait(self.deadline(k))
            self.lateness[k] = late = self._started - self.deadline(k)
            if late > self.config.resync_steps * self.step:     # a stall: start the clock again from here
                self.t0 += late
                self.resyncs += 1
                self.dropped += late

    def end(self, time_s):
        """The work of the step from `time_s` is done: note its compute time and whether it overran;
        under the policy "stop" an overrun raises a CosimError naming the step."""
        k = self.done
        self.last = now = time.perf_counter()
        self.compute[k] = now - self._started
        self.done += 1
        if k == 0:
            self.t0 = self.origin = now - self.step
            return
        over = now - self.deadline(k + 1)
        if over > 0:
            self.overruns += 1
            if self.config.overrun == "stop":
                raise CosimError(
                    f"step {k} (t = {time_s:g} s to {time_s + self.step:g} s) overran its deadline by "
                    f"{1e3 * over:.2f} ms: it started {1e3 * self.lateness[k]:.2f} ms late and took "
                    f"{1e3 * self.compute[k]:.2f} ms of a {1e3 * self.step:g} ms step (overrun policy: stop)",
                    where="real time",
                    hint="the policy 'continue' (--overrun continue) counts overruns instead of stopping")

    def finish(self):
        """After the last step: hold it until its end, t0 + N h."""
        if self.done:
            self.last = self._wait(self.deadline(self.done))

    def _wait(self, deadline):
        """Sleep until `spin` s before `deadline`, then spin until it; return the clock then."""
        pause = deadline - self.config.spin - time.perf_counter()
        if pause > 0:
            time.sleep(pause)
        now = time.perf_counter()
        while now < deadline:
            now = time.perf_counter()
        return now
