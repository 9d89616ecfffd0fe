"""`InProcessUnit`: one of our slave classes run directly in this interpreter, with the same variables
and calls as its FMU and no FMI layer (the results are bit-identical to the FMU's)."""
from .base import Unit, UnitError, Variable, check_fmi_type


_VARIABLES = {}        # slave class -> {name: Variable}: our slaves declare the same variables in every instance


def class_variables(slave_class):
    """The variables of `slave_class` (described once per process, from an instance of its own)."""
    if slave_class not in _VARIABLES:
        described = slave_class(instance_name=slave_class.__name__, resources=None).describe()
        _VARIABLES[slave_class] = {row["name"]: Variable.from_description(row) for row in described}
    return _VARIABLES[slave_class]


class InProcessUnit(Unit):
    """One of our slave classes run directly: the same variables and calls as its FMU, no FMI layer.
    The slave is instantiated when first needed (fmi2Instantiate, as `setup` starts), so a system built
    only to be checked (a sweep's cases) costs no instance."""

    def __init__(self, name, slave_class):
        self.name = name
        self.slave_class = slave_class
        self._instance = None
        self.variables = dict(class_variables(slave_class))
        self._time = None

    @property
    def _slave(self):
        if self._instance is None:
            self._instance = self.slave_class(instance_name=self.name, resources=None)
        return self._instance

    @property
    def source(self):
        return f"{self.slave_class.__module__}.{self.slave_class.__name__}"

    def _call(self, call, fn):
        try:
            return fn()
        except Exception as exc:
            raise UnitError(self.name, call, self._time, f"{type(exc).__name__}: {exc}") from exc

    def setup(self, start_time, stop_time):
        self._call("setup_experiment", lambda: self._slave.setup_experiment(start_time, stop_time, None))

    def enter_initialization(self):
        self._call("enter_initialization_mode", self._slave.enter_initialization_mode)

    def exit_initialization(self):
        self._call("exit_initialization_mode", self._slave.exit_initialization_mode)

    def getter(self, fmi_type):
        call = f"get_{check_fmi_type(fmi_type).lower()}"
        read = getattr(self._slave, call)
        return lambda vrs: self._call(call, lambda: read(vrs))

    def setter(self, fmi_type):
        call = f"set_{check_fmi_type(fmi_type).lower()}"
        write = getattr(self._slave, call)
        return lambda vrs, values: self._call(call, lambda: write(list(vrs), list(values)))

    def real_reader(self, vrs):
        """The slave's own array gather (fmus/common/fmi.py), no list per call."""
        return self._fast("get_real", self._call("get_real", lambda: self._slave.real_reader(list(vrs))))

    def real_writer(self, vrs):
        """The slave's own array scatter (fmus/common/fmi.py), no list per call."""
        return self._fast("set_real", self._call("set_real", lambda: self._slave.real_writer(list(vrs))))

    def _fast(self, call, fn):
        """`fn` with its exceptions turned into UnitError, without a closure per call."""
        def checked(*args):
            try:
                return fn(*args)
            except Exception as exc:
                raise UnitError(self.name, call, self._time, f"{type(exc).__name__}: {exc}") from exc
        return checked

    def do_step(self, time, step):
        self._time = time
        slave = self._slave
        try:
            ok = slave.do_step(time, step)
        except Exception as exc:
            raise UnitError(self.name, "do_step", time, f"{type(exc).__name__}: {exc}") from exc
        messages = logged_errors(slave) if slave.log_queue else []
        if ok is False:
            raise UnitError(self.name, "do_step", time,
                            "\n".join(messages[-5:]) or "the unit reported that the step failed")

    def terminate(self):
        if self._instance is not None:        # (a unit never set up has no instance to end)
            self._call("terminate", self._instance.terminate)


def logged_errors(slave):
    """The error messages a pythonfmu slave logged since the last call, taken off its log queue."""
    messages = [msg.msg for msg in slave.log_queue if msg.status.value >= 2]
    slave.log_queue.clear()
    return messages
