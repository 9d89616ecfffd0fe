"""A unit's time on its communication grid: whole steps counted, never a float time compared.

FMI gives a unit its communication point and step as floats (fmi2DoStep's currentCommunicationPoint and
communicationStepSize), and masters get them differently: ours passes tick / TICKS_PER_SECOND and the
step exactly, OMSimulator sums its steps (2.1599999999999997 for 2.16 s) and passes the difference of
two sums as the step (0.009999999999999787 for 0.01 s). A decision taken on such a float (a sample
due, an event reached, a duration elapsed, a sum of steps against a period) then falls a step apart
between masters. The rule every unit follows (docs/master.md, "Time in the units"):

- the grid is laid by the first step: t0 its communication point, h its step size;
- each later step must end within TOLERANCE steps of a grid point k, which is the unit's time: the
  next point (one step of h, whatever rounding the host's step carries) or the point already
  reached (a host's rounding remainder, e.g. OMSimulator stepping onto its stop time: nothing happens);
  or, once, short of the next point: a last step cut short at a stop time off the grid (fmpy and
  OMSimulator clip their last step), made with the host's size and reaching no grid point, after which
  the unit takes no further step; any other step is refused (the units need a fixed step; their
  modelDescription keeps canHandleVariableCommunicationStepSize="true", without which fmpy stops
  short of such a stop time instead of cutting its last step);
- samples, switches and durations are decided on k and on whole numbers of steps (`whole_steps`); only
  a continuous function of time (a path) may take the host's float time as given.
"""
import math

TOLERANCE = 1e-6   # in steps: a point or a duration this close to a whole number of steps counts as on it


def whole_steps(seconds, h):
    """A duration in whole steps of h, rounded up: the first grid point at or after it (a duration within
    TOLERANCE steps above a whole number counts as that number)."""
    return max(0, math.ceil(seconds / h - TOLERANCE))


def every_step(rate, h):
    """Whether a sample rate (Hz; 0: at every communication step) gives a new sample at every step of h."""
    return rate == 0.0 or rate * h >= 1.0


class StepClock:
    """The grid point k a unit has reached, from its start t0 on a fixed step h (both from the first step).

    `advance(current_time, step_size)` serves fmi2DoStep, `reach(t_end)` a model stepped to a point;
    both return the step the unit makes: h to the next grid point, 0.0 for a step onto the point already
    reached, the host's own size for a last step cut short (`cut` is then True).
    """

    def __init__(self, t0=None):
        self.t0 = None if t0 is None else float(t0)
        self.h = None
        self.k = 0
        self.cut = False

    def advance(self, current_time, step_size):
        """A doStep from current_time over step_size; the first one lays the grid (t0, h) as given."""
        if self.h is None:
            if not step_size > 0.0:
                raise ValueError(f"the first step has size {step_size} s: it must be > 0")
            if self.t0 is None:
                self.t0 = float(current_time)
            elif abs(current_time - self.t0) > TOLERANCE * step_size:
                raise ValueError(f"the first step starts at {current_time} s, not at the start {self.t0} s")
            self.h, self.k = float(step_size), 1
            return self.h
        step = self.reach(current_time + step_size)
        return float(step_size) if self.cut else step

    def reach(self, t_end):
        """A step ending at t_end (the step made, as `advance`); the first one lays the grid with
        h = t_end - t0. ValueError for any other point, or for any step after a cut one."""
        if self.t0 is None:
            raise ValueError("the clock has no start time: give t0, or step it with advance")
        if self.h is None:
            h = t_end - self.t0
            if not h > 0.0:
                raise ValueError(f"the first step ends at {t_end} s, not after the start {self.t0} s")
            self.h, self.k = h, 1
            return h
        n = (t_end - self.t0) / self.h
        k = round(n)
        if not self.cut and abs(n - k) <= TOLERANCE and k in (self.k, self.k + 1):
            steps, self.k = k - self.k, k
            return steps * self.h
        if not self.cut and self.k < n < self.k + 1:
            self.cut = True
            return (n - self.k) * self.h
        raise ValueError(f"communication point {t_end} s is not the next point of the fixed step {self.h} s "
                         f"from {self.t0} s (step {self.k} reached{', then a last step cut short' * self.cut}): "
                         "this unit needs a fixed step")

    def reached(self, t_event):
        """Whether the grid point reached lies at or after t_event (within TOLERANCE steps): an event's
        instant taken on the grid, the first point at or after it. Before the first step (no h yet),
        whether the start lies at or after it."""
        if self.h is None:
            return self.t0 is not None and self.t0 >= t_event
        return self.k >= math.ceil((t_event - self.t0) / self.h - TOLERANCE)
