"""The master's roles against fake units, no FMU built (as libcosim's fixed_step_algorithm_test drives
mock slaves): the algorithms and their registry, the typed exchange, the event kinds and their
schedule, the observers and the execution's call order."""
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from cosim.algorithm import ALGORITHMS, GaussSeidel, Jacobi, algorithm_names, make_algorithm
from cosim.errors import CosimError
from cosim.events import RampEvent, SetEvent
from cosim.execution import Execution
from cosim.events import EventSchedule, Manipulator
from cosim.observers.observer import Observer
from cosim.observers.timing import StepTimer
from cosim.observers.recorder import CsvRecorder
from cosim.runner import run_system
from cosim.scenario import load
from cosim.connections import Connection
from cosim.system import TICKS_PER_SECOND, System
from cosim.units import Unit, UnitError, Variable
from conftest import write_scenario

H = 0.1
TICKS = round(H * TICKS_PER_SECOND)


def var(name, vr, causality, fmi_type="Real", start=0.0, variability="continuous"):
    """A variable of a FakeUnit: its outputs change in doStep only (no direct feed-through)."""
    return Variable(name, vr, fmi_type, causality, variability, None, start, None, "",
                    depends_on=() if causality == "output" else None)


class FakeUnit(Unit):
    """A unit in plain Python: `law(time, step, inputs) -> outputs` runs at each doStep; every call is logged."""

    def __init__(self, name, variables, law=None, calls=None):
        self.name = name
        self.variables = {v.name: v for v in variables}
        self.values = {(v.type, v.vr): v.start for v in variables}
        self.law = law
        self.calls = calls if calls is not None else []
        self.seen = []                          # the inputs at each doStep

    @property
    def source(self):
        return "fake"

    def setup(self, start_time, stop_time):
        self.calls.append((self.name, "setup"))

    def enter_initialization(self):
        self.calls.append((self.name, "enter"))

    def exit_initialization(self):
        self.calls.append((self.name, "exit"))

    def getter(self, fmi_type):
        def get(vrs):
            self.calls.append((self.name, f"get{fmi_type}"))
            return [self.values[fmi_type, vr] for vr in vrs]
        return get

    def setter(self, fmi_type):
        def put(vrs, values):
            self.calls.append((self.name, f"set{fmi_type}"))
            for vr, value in zip(vrs, values):
                self.values[fmi_type, vr] = value
        return put

    def do_step(self, time, step):
        self.calls.append((self.name, "step"))
        inputs = {v.name: self.values[v.type, v.vr] for v in self.variables.values() if v.causality == "input"}
        self.seen.append((round(time, 9), inputs))
        if self.law is not None:
            for name, value in self.law(time, step, inputs).items():
                v = self.variables[name]
                self.values[v.type, v.vr] = value

    def terminate(self):
        self.calls.append((self.name, "terminate"))


def clock(calls=None):
    """y = the time at the end of the step."""
    return FakeUnit("clock", [var("y", 0, "output")], lambda t, h, _: {"y": t + h}, calls)


def follower(calls=None):
    """Holds the input it saw; y = u."""
    return FakeUnit("follower", [var("u", 0, "input"), var("y", 1, "output")], lambda t, h, i: {"y": i["u"]},
                    calls)


def connect(src, src_var, dst, dst_var, factor=1.0, offset=0.0):
    return Connection(src.name, src.variables[src_var], dst.name, dst.variables[dst_var], factor, offset)


def system(units, connections, stop=0.5, events=(), record=(), scheme="gauss-seidel", tmp=None):
    scenario = SimpleNamespace(path=f"{tmp}/fake.yaml" if tmp else "fake.yaml", sha256="0" * 64, name="fake",
                               spec=SimpleNamespace(step=H))
    units = {u.name: u for u in units}
    return System(scenario, units, list(connections), list(events), list(record), 0, round(stop * TICKS_PER_SECOND),
                  TICKS, 1, list(units), scheme, {name: [] for name in units})


def run(algorithm_name, units, connections, **kwargs):
    sys_ = system(units, connections, **kwargs)
    algorithm = make_algorithm(algorithm_name)
    return Execution(sys_, algorithm).run()


# -- algorithms -------------------------------------------------------------------------------------

def test_registry_names_both_schemes_and_the_schema_reads_it(tmp_path):
    assert algorithm_names() == ("jacobi", "gauss-seidel")
    assert isinstance(make_algorithm("jacobi"), Jacobi) and isinstance(make_algorithm("gauss-seidel"), GaussSeidel)
    path = write_scenario(tmp_path, "stop: 1\nstep: 0.1\nalgorithm: {type: seidel}\nunits: {a: {builtin: vehicle}}\n")
    with pytest.raises(CosimError) as caught:
        load(path)
    assert ":3: algorithm.type" in str(caught.value) and "'jacobi' or 'gauss-seidel'" in str(caught.value)


@pytest.mark.parametrize("scheme, lag", [("jacobi", 1), ("gauss-seidel", 0)])
def test_a_follower_sees_its_source_a_step_late_under_jacobi_and_at_once_under_gauss_seidel(scheme, lag):
    source, target = clock(), follower()
    result = run(scheme, [source, target], [connect(source, "y", target, "u")])
    assert result.complete
    # the input the follower stepped with from t: the clock's output at t (Jacobi) or t + h (Gauss-Seidel)
    assert [u["u"] for _, u in target.seen] == pytest.approx([H * (k + 1 - lag) for k in range(5)])


def test_steps_around_a_loop_by_scheme():
    loop, order = ["a", "b", "c"], ["a", "b", "c"]
    assert ALGORITHMS["jacobi"].steps_around(loop, order) == 3
    assert ALGORITHMS["gauss-seidel"].steps_around(loop, order) == 1      # only c -> a goes back
    assert ALGORITHMS["gauss-seidel"].steps_around(["c", "b", "a"], order) == 2


def test_initialisation_sequence_is_fmi_2_order():
    calls = []
    source, target = clock(calls), follower(calls)
    run("gauss-seidel", [source, target], [connect(source, "y", target, "u")], stop=0.1)
    lifecycle = [c for c in calls if c[1] in ("setup", "enter", "exit", "step", "terminate")]
    assert lifecycle == [("clock", "setup"), ("follower", "setup"), ("clock", "enter"), ("follower", "enter"),
                         ("clock", "exit"), ("follower", "exit"), ("clock", "step"), ("follower", "step"),
                         ("clock", "terminate"), ("follower", "terminate")]


# -- typed exchange ---------------------------------------------------------------------------------

def test_each_fmi_type_crosses_with_its_own_call_and_only_reals_are_converted():
    src = FakeUnit("src", [var("x", 0, "output", start=2.0), var("n", 0, "output", "Integer", 7),
                           var("b", 0, "output", "Boolean", True)])
    dst = FakeUnit("dst", [var("x", 5, "input"), var("n", 5, "input", "Integer", 0),
                           var("b", 5, "input", "Boolean", False)])
    links = [connect(src, "x", dst, "x", factor=100.0, offset=1.0), connect(src, "n", dst, "n"),
             connect(src, "b", dst, "b")]
    result = run("jacobi", [src, dst], links, stop=0.1)
    assert result.complete
    time, inputs = dst.seen[0]
    assert inputs == {"x": 201.0, "n": 7, "b": True}
    assert type(inputs["n"]) is int and type(inputs["b"]) is bool
    # one call per (unit, FMI type): the same value reference 0 (or 5) in three types never collides
    assert {c[1] for c in src.calls if c[1].startswith("get")} == {"getReal", "getInteger", "getBoolean"}
    assert {c[1] for c in dst.calls if c[1].startswith("set") and c[1] != "setup"} == {"setReal", "setInteger",
                                                                                  "setBoolean"}


def test_a_non_finite_output_stops_the_run_naming_unit_variable_and_time():
    bad = FakeUnit("bad", [var("y", 0, "output")], lambda t, h, _: {"y": math.nan if t >= 0.2 else 1.0})
    target = follower()
    result = run("jacobi", [bad, target], [connect(bad, "y", target, "u")])
    assert not result.complete and isinstance(result.error, UnitError)
    assert result.error.unit == "bad" and result.error.call == "get outputs"
    assert result.error.time == pytest.approx(0.3) and "y = nan is not finite" in result.error.message


# -- events -----------------------------------------------------------------------------------------

def test_set_and_ramp_events_apply_themselves_through_the_schedule():
    target = FakeUnit("t", [var("u", 0, "input", start=10.0), var("k", 1, "input", "Integer", 0)])
    units = {"t": target}
    to_ticks = lambda s: round(s * TICKS_PER_SECOND)                             # noqa: E731
    ramp = RampEvent(at=0.1, ramp="t.u", to=-10.0, duration=0.4).resolve(
        to_ticks(0.1), "t", target.variables["u"], None, to_ticks)
    step = SetEvent(at=0.2, set="t.k", value=3).resolve(
        to_ticks(0.2), "t", target.variables["k"], lambda key, value: value, to_ticks)
    schedule, written = EventSchedule([step, ramp]), []
    for k in range(7):
        schedule.apply(k * TICKS, units)
        written.append((target.values["Real", 0], target.values["Integer", 1]))
    assert [u for u, _ in written] == pytest.approx([10.0, 10.0, 5.0, 0.0, -5.0, -10.0, -10.0])
    assert [n for _, n in written] == [0, 0, 3, 3, 3, 3, 3]
    assert ramp.describe(TICKS_PER_SECOND) == {"time": 0.1, "unit": "t", "variable": "u", "value": None,
                                               "to": -10.0, "duration": 0.4}


def test_ramping_a_non_real_is_refused_by_its_kind():
    k = var("k", 1, "input", "Integer", 0)
    with pytest.raises(ValueError) as caught:
        RampEvent(at=0.1, ramp="t.k", to=1, duration=1).resolve(0, "t", k, None, lambda s: 0)
    assert caught.value.args == (None, "t.k is Integer; only Real variables can be ramped")


@pytest.mark.parametrize("entry, where, message", [
    ("{at: 0.1, set: a.u, value: 1}", None, None),
    ("{at: 0.1, ramp: a.u, to: 1, duration: 0.5}", None, None),
    ("{at: 0.1, value: 1}", ":5: events.0", "an event is either `set: UNIT.VARIABLE` with `value`, or "
                                             "`ramp: UNIT.VARIABLE` with `to` and `duration`"),
    ("{at: 0.1, set: a.u, ramp: a.u, value: 1}", ":5: events.0", "an event is either"),
    ("{at: 0.1, set: a.u, value: 1, to: 2}", ":5: events.0.to", "unknown key 'to' for this kind of entry"),
    ("{at: 0.1, ramp: a.u, to: 1, duration: -1}", ":5: events.0.duration", "must be > 0, got -1"),
])
def test_event_entries_are_told_apart_by_their_keyword(tmp_path, entry, where, message):
    path = write_scenario(tmp_path, f"stop: 1\nstep: 0.1\nunits: {{a: {{builtin: vehicle}}}}\nevents:\n  - {entry}\n")
    if message is None:
        kind = load(path).spec.events[0]
        assert type(kind) is (SetEvent if "set:" in entry else RampEvent)
        return
    with pytest.raises(CosimError) as caught:
        load(path)
    assert f"{where}: {message}" in str(caught.value)


# -- observers, manipulators, execution -------------------------------------------------------------

class Journal(Observer):
    def __init__(self, log):
        self.log = log

    def simulation_initialized(self, execution, time):
        self.log.append(("initialized", time))

    def step_complete(self, execution, time):
        self.log.append(("step", round(time, 9), execution.tick))

    def simulation_ended(self, execution, result):
        self.log.append(("ended", result.complete))


class Poke(Manipulator):
    def __init__(self, log):
        self.log = log

    def step_commencing(self, execution, time):
        self.log.append(("commencing", round(time, 9)))


def test_the_loop_calls_manipulators_before_and_observers_after_each_step():
    log = []
    sys_ = system([clock()], [], stop=0.2)
    result = Execution(sys_, make_algorithm("jacobi"), observers=[Journal(log)], manipulators=[Poke(log)]).run()
    assert result.complete and result.simulated == pytest.approx(0.2)
    assert log == [("initialized", 0.0), ("commencing", 0.0), ("step", 0.1, TICKS), ("commencing", 0.1),
                   ("step", 0.2, 2 * TICKS), ("ended", True)]


def test_step_timer_hears_every_unit_and_only_listeners_are_timed():
    source, target = clock(), follower()
    sys_ = system([source, target], [connect(source, "y", target, "u")])
    timer = StepTimer()
    result = Execution(sys_, make_algorithm("gauss-seidel"), observers=[timer]).run()
    assert set(result.unit_time) == {"clock", "follower"} and all(t > 0 for t in result.unit_time.values())
    assert result.summary["unit_wall_s"].keys() == {"clock", "follower"}
    algorithm = make_algorithm("jacobi")
    Execution(system([clock()], []), algorithm, observers=[Journal([])]).run()
    assert algorithm._on_unit_stepped is None          # nobody listens: doStep is not timed


class Fails(Observer):
    """An observer that gives up a quarter of a second into the run."""

    def step_complete(self, execution, time):
        if time > 0.25:
            raise RuntimeError("observer gave up")


def failing_run(tmp_path, source):
    """A run of the clock `source` into tmp_path / run.csv that Fails stops at t = 0.3 s."""
    sys_ = system([source], [], stop=0.5, record=[("clock", source.variables["y"])], tmp=tmp_path)
    return Execution(sys_, make_algorithm("jacobi"), observers=[Fails(), CsvRecorder(tmp_path / "run.csv", sys_)]).run()


def test_a_failing_observer_stops_the_run_and_the_recorder_keeps_what_it_has(tmp_path):
    source = clock()
    result = failing_run(tmp_path, source)
    assert not result.complete and str(result.error) == "observer gave up"
    assert result.output == tmp_path / "run.incomplete.csv" and not (tmp_path / "run.csv").exists()
    assert [row[0] for row in result.rows] == pytest.approx([0.0, 0.1, 0.2])   # it watches before the recorder
    assert ("clock", "terminate") in source.calls


def test_a_run_that_fails_never_touches_an_earlier_complete_result(tmp_path):
    source = clock()
    sys_ = system([source], [], stop=0.5, record=[("clock", source.variables["y"])], tmp=tmp_path)
    done = run_system(sys_, tmp_path / "run.csv")
    kept = {p.name: p.read_bytes() for p in (tmp_path / "run.csv", tmp_path / "run.meta.json")}
    result = failing_run(tmp_path, clock())
    assert done.complete and not result.complete and result.output == tmp_path / "run.incomplete.csv"
    assert {name: (tmp_path / name).read_bytes() for name in kept} == kept          # to the byte
    meta = json.loads((tmp_path / "run.incomplete.meta.json").read_text())
    assert meta["summary"]["earlier_complete_result"] == str(tmp_path / "run.csv")


def test_a_full_disk_keeps_the_earlier_complete_result_and_says_so(tmp_path, monkeypatch):
    import errno

    import cosim.observers.recorder

    source = clock()
    sys_ = system([source], [], stop=0.3, record=[("clock", source.variables["y"])], tmp=tmp_path)
    run_system(sys_, tmp_path / "run.csv")
    kept = (tmp_path / "run.csv").read_bytes()

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(cosim.observers.recorder.pa_csv, "write_csv", full)
    source = clock()
    sys_ = system([source], [], stop=0.3, record=[("clock", source.variables["y"])], tmp=tmp_path)
    with pytest.raises(CosimError) as caught:
        run_system(sys_, tmp_path / "run.csv")
    assert caught.value.message == f"cannot write the results of this run to {tmp_path / 'run.csv'}: No space left on device"
    assert caught.value.hint.endswith(f"{tmp_path / 'run.csv'}, a complete result of an earlier run, is kept as it was")
    assert (tmp_path / "run.csv").read_bytes() == kept
    assert sorted(p.name for p in tmp_path.iterdir() if p.suffix in (".part", ".csv")) == ["run.csv"]


def test_a_complete_run_removes_a_stale_incomplete_result(tmp_path):
    (tmp_path / "run.incomplete.csv").write_text("time\n")
    (tmp_path / "run.incomplete.meta.json").write_text("{}")
    source = clock()
    sys_ = system([source], [], stop=0.3, record=[("clock", source.variables["y"])], tmp=tmp_path)
    result = run_system(sys_, tmp_path / "run.csv")
    assert result.complete and result.output == tmp_path / "run.csv"
    assert not (tmp_path / "run.incomplete.csv").exists() and not (tmp_path / "run.incomplete.meta.json").exists()
    meta = json.loads((tmp_path / "run.meta.json").read_text())
    assert meta["complete"] and meta["summary"]["unit_wall_s"].keys() == {"clock"}
    assert "metrics" not in meta["summary"]                 # the generic master computes no mission metrics


@pytest.mark.parametrize("scheme, lag, reads_per_step", [("gauss-seidel", 0, 2), ("jacobi", 1, 3)])
def test_the_recorder_takes_gauss_seidels_reads_and_records_what_it_would_read_itself(tmp_path, scheme, lag,
                                                                                      reads_per_step):
    """Under Gauss-Seidel each unit is read once per step, for its connections and the recording at once
    (the read after its doStep is final for the step); under Jacobi the recorder reads for itself. Either
    way a row holds the values at its time, inputs included."""
    calls = []
    source, sink = clock(calls), follower(calls)
    record = [("clock", source.variables["y"]), ("follower", sink.variables["u"]), ("follower", sink.variables["y"])]
    sys_ = system([source, sink], [connect(source, "y", sink, "u")], stop=0.5, record=record, scheme=scheme,
                  tmp=tmp_path)
    result = run_system(sys_, tmp_path / "run.csv")
    assert result.complete, result.error
    expected = [[t, t, max(t - lag * H, 0.0), max(t - lag * H, 0.0)] for t in (0.1 * k for k in range(6))]
    np.testing.assert_allclose(result.rows, expected, rtol=0, atol=1e-12)
    clock_steps = [i for i, call in enumerate(calls) if call == ("clock", "step")]
    between = calls[clock_steps[2]:clock_steps[3]]                  # one whole step in the middle of the run
    assert sum(call[1] == "getReal" for call in between) == reads_per_step


def test_the_counters_of_a_units_link_reach_the_summary_and_its_lines(tmp_path):
    """A unit that keeps counters (a DCP slave's link) has them in summary["links"]; the printed line
    names the counts that are not zero."""
    from cosim.observers.links import describe_links

    source = clock()
    source.counters = lambda: {"steps": len(source.seen), "lost": 0, "late": 2}
    sys_ = system([source], [], stop=0.3, record=[("clock", source.variables["y"])], tmp=tmp_path)
    result = run_system(sys_, tmp_path / "run.csv")
    assert result.summary["links"] == {"clock": {"steps": 3, "lost": 0, "late": 2}}
    assert describe_links(result.summary) == ["link clock: steps 3, late 2"]
    assert json.loads((tmp_path / "run.meta.json").read_text())["summary"]["links"]["clock"]["late"] == 2


def test_the_master_runs_without_the_mission_which_it_never_imports(tmp_path):
    """The master's arrows point one way (issue 33): with `mission` made unimportable, the CLI, the runner
    and the sweeps' execution import, and a scenario runs; the mission joins only as an entry point."""
    import subprocess
    import sys
    scenario = tmp_path / "short.yaml"
    scenario.write_text("step: 0.01\nstop: 0.05\nunits:\n  vehicle:\n    builtin: vehicle\n"
                        "    inputs: {tau_X: 1.0, V_c_*: 0.0}\n")
    code = ("import sys; sys.modules['mission'] = None\n"
            "import cosim.cli, cosim.runner, cosim.sweep.execute, cosim.analysis\n"
            "from cosim.scenario import load\nfrom cosim.system import build_system\n"
            f"r = cosim.runner.run_system(build_system(load({str(scenario)!r}), mode='in-process'), None)\n"
            "assert r.complete and r.metrics == {}, r.error\nprint('ran', len(r.rows))\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and "ran 6" in done.stdout, done.stderr
