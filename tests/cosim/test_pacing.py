"""Real-time pacing against fake units (no FMU): absolute deadlines that do not drift, overruns counted
or stopping the run, the statistics in the summary. Margins are steps, not microseconds: these tests
run on a loaded 2-core machine."""
import json
import time
from types import SimpleNamespace

import numpy as np
import pytest
from click.testing import CliRunner

from cosim.algorithm import make_algorithm
from cosim.cli import main
from cosim.errors import CosimError
from cosim.execution import Execution
from cosim.pacing import RealTime
from cosim.observers.real_time import RealTimeStats, describe
from cosim.runner import run_system
from cosim.scenario import load
from cosim.system import TICKS_PER_SECOND, System
from cosim.units import Unit, Variable
from conftest import ROOT, write_scenario

Y = Variable("y", 0, "Real", "output", "continuous", None, 0.0, None, "")


class Worker(Unit):
    """A unit whose doStep from step k takes `work(k)` s of wall time; y = the time at its end."""

    def __init__(self, work):
        self.name = "worker"
        self.variables = {"y": Y}
        self.work = work
        self.y = 0.0
        self.steps = 0

    @property
    def source(self):
        return "fake"

    def setup(self, start_time, stop_time):
        pass

    def enter_initialization(self):
        pass

    def exit_initialization(self):
        pass

    def getter(self, fmi_type):
        return lambda vrs: [self.y for _ in vrs]

    def setter(self, fmi_type):
        return lambda vrs, values: None

    def do_step(self, time_s, step):
        seconds = self.work(self.steps)
        if seconds:
            time.sleep(seconds)
        self.steps += 1
        self.y = time_s + step

    def terminate(self):
        pass


def system(unit, step, steps, tmp=None):
    scenario = SimpleNamespace(path=f"{tmp}/fake.yaml", sha256="0" * 64, name="fake", spec=SimpleNamespace(step=step))
    ticks = round(step * TICKS_PER_SECOND)
    return System(scenario, {"worker": unit}, [], [], [("worker", Y)], 0, steps * ticks, ticks, 1, ["worker"],
                  "jacobi", {"worker": []})


def paced(unit, step, steps, policy="continue"):
    execution = Execution(system(unit, step, steps), make_algorithm("jacobi"), observers=[RealTimeStats()],
                          real_time=RealTime(overrun=policy))
    return execution, execution.run()


def test_the_loop_keeps_absolute_deadlines_and_slow_steps_do_not_shift_the_later_ones():
    step, steps = 0.005, 200
    slow = {10: 0.015, 11: 0.015, 60: 0.015}             # each of these overruns; the loop must catch up
    execution, result = paced(Worker(lambda k: slow.get(k, 0.001)), step, steps)
    pacer = execution.pacer
    assert result.complete and pacer.done == steps
    assert (pacer.lateness >= 0).all()                    # no step starts before its deadline
    assert steps * step <= pacer.last - pacer.t0 < (steps + 4) * step      # the end is t0 + N h, give or take
    assert np.median(pacer.lateness[100:]) < step         # caught up: the late start did not carry on
    assert result.summary["real_time"]["overruns"] >= 3


def test_after_a_stall_the_clock_starts_again_instead_of_a_burst_of_catch_up_steps():
    """A 0.5 s stall of the master at step 20 of a 10 ms loop: the step after it starts 0.49 s late and
    re-synchronises the clock; the steps after that are on time again (no burst of 49 steps run back to
    back), the stall is one overrun and one re-synchronisation, and the real-time factor says time was
    lost."""
    step, steps = 0.01, 80
    execution, result = paced(Worker(lambda k: 0.5 if k == 20 else 0.0), step, steps)
    pacer, stats = execution.pacer, result.summary["real_time"]
    assert result.complete and pacer.resyncs == 1 and pacer.lateness[21] > 0.45
    assert pacer.lateness[22:].max() < 2 * step              # on time again at once
    assert stats["overruns"] >= 1 and stats["resync_dropped_ms"] > 450
    assert stats["real_time_factor"] < 0.7                   # 0.79 s of run for 0.5 s of stall
    line = describe(result.summary)[0]
    assert "1 re-synchronisation after stalls" in line


def test_a_slow_start_up_step_starts_the_clock_instead_of_making_the_next_steps_late():
    step, steps = 0.01, 30
    execution, result = paced(Worker(lambda k: 0.2 if k == 0 else 0.0), step, steps)
    stats = result.summary["real_time"]
    assert result.complete and stats["start_up_ms"] >= 200
    assert stats["lateness_ms"]["max"] < 5 * step * 1e3     # no burst of 20 steps catching up
    assert execution.pacer.t0 + steps * step <= execution.pacer.last


def test_overruns_are_counted_under_continue_and_the_statistics_say_so():
    step, steps, slow = 0.04, 20, {3, 8, 13}
    execution, result = paced(Worker(lambda k: 0.06 if k in slow else 0.0), step, steps)
    assert result.complete
    stats = result.summary["real_time"]
    # a step of 1.5 h overruns; the next one starts h/2 late, still finishes in time
    assert stats["overruns"] == 3 and stats["steps"] == steps - 1 and stats["overrun_policy"] == "continue"
    assert stats["lateness_ms"]["max"] >= 15 and stats["compute_ms"]["max"] >= 60
    assert stats["lateness_ms"]["median"] <= stats["lateness_ms"]["p99"] <= stats["lateness_ms"]["max"]
    assert 0.9 < stats["real_time_factor"] <= 1.0


def test_an_overrun_under_stop_ends_the_run_naming_the_step_and_keeps_the_results(tmp_path):
    step, steps = 0.04, 10
    sys_ = system(Worker(lambda k: 0.06 if k == 4 else 0.0), step, steps, tmp=tmp_path)
    result = run_system(sys_, tmp_path / "run.csv", real_time=RealTime(overrun="stop"))
    assert not result.complete and isinstance(result.error, CosimError)
    assert result.error.where == "real time"
    assert result.error.message.startswith("step 4 (t = 0.16 s to 0.2 s) overran its deadline by ")
    assert "took 6" in result.error.message and "overrun policy: stop" in result.error.message
    assert result.simulated == pytest.approx(0.2)
    assert [row[0] for row in result.rows] == pytest.approx([0.0, 0.04, 0.08, 0.12, 0.16, 0.2])
    meta = json.loads((tmp_path / "run.incomplete.meta.json").read_text())
    assert meta["summary"]["real_time"]["overruns"] == 1 and meta["summary"]["real_time"]["steps"] == 4


def test_the_statistics_reach_the_sidecar_and_the_printed_summary_only_when_paced(tmp_path):
    sys_ = system(Worker(lambda k: 0.0), 0.01, 30, tmp=tmp_path)
    result = run_system(sys_, tmp_path / "paced.csv", real_time=True)
    stats = json.loads((tmp_path / "paced.meta.json").read_text())["summary"]["real_time"]
    assert stats == result.summary["real_time"]
    assert set(stats) == {"overrun_policy", "step_ms", "steps", "lateness_ms", "compute_ms", "overruns",
                          "resyncs", "resync_dropped_ms", "real_time_factor", "start_up_ms"}
    assert set(stats["lateness_ms"]) == {"median", "p99", "max"} and stats["steps"] == 29
    lines = describe(result.summary)
    assert lines[0].startswith("real time (10 ms steps, overrun policy continue): lateness median ")
    assert f"{stats['overruns']} overrun{'' if stats['overruns'] == 1 else 's'} in 29 steps" in lines[0]
    plain = run_system(system(Worker(lambda k: 0.0), 0.01, 30, tmp=tmp_path), tmp_path / "plain.csv")
    assert "real_time" not in plain.summary and describe(plain.summary) == []


def test_a_bad_overrun_policy_is_a_clear_error():
    with pytest.raises(CosimError) as caught:
        RealTime(overrun="hard")
    assert "unknown overrun policy 'hard'" in str(caught.value) and "'continue'" in str(caught.value)
    with pytest.raises(CosimError):
        RealTime(spin=-1)


@pytest.mark.parametrize("args, message", [
    (["--real-time", "--overrun", "hard"], "'hard' is not one of 'continue', 'stop'"),
    (["--overrun", "stop"], "--overrun applies to a --real-time run"),
])
def test_the_command_line_refuses_a_bad_overrun_option(tmp_path, args, message):
    result = CliRunner().invoke(main, ["run", str(ROOT / "scenarios" / "thrust_observer.yaml"), *args])
    assert result.exit_code == 2 and message in result.output
    assert "Traceback" not in result.output


def test_a_scenario_paces_itself_and_names_its_overrun_policy(tmp_path):
    """real_time: {paced: true, overrun: stop} in the scenario: the CLI paces it without --real-time,
    under that policy; a bad policy is refused at its line."""
    scenario = write_scenario(tmp_path, """
step: 0.01
stop: 0.1
mode: in-process
units:
  reference: {builtin: reference}
output: {record: [reference.z_r]}
real_time: {paced: true, overrun: stop}
""")
    spec = load(scenario).spec
    assert spec.real_time.paced and spec.real_time.overrun == "stop"
    start = time.perf_counter()
    result = CliRunner().invoke(main, ["run", str(scenario), "-o", str(tmp_path / "r.csv"), "--no-progress"])
    assert result.exit_code == 0, result.output
    assert "overrun policy stop" in result.output and time.perf_counter() - start >= 0.09
    bad = write_scenario(tmp_path, scenario.read_text().replace("overrun: stop", "overrun: sometimes"), "bad.yaml")
    result = CliRunner().invoke(main, ["check", str(bad)])
    assert result.exit_code != 0 and "bad.yaml:8: real_time.overrun" in result.output, result.output


@pytest.mark.parametrize("overruns, resyncs, words", [
    (0, 0, "0 overruns in 1 step;"), (1, 1, "1 overrun in 1 step, 1 re-synchronisation after stalls"),
    (2, 3, "2 overruns in 1 step, 3 re-synchronisations after stalls")])
def test_the_counts_of_the_paced_summary_agree_with_their_nouns(overruns, resyncs, words):
    ms = {"median": 0.0, "p99": 0.0, "max": 0.0}
    stats = {"step_ms": 10.0, "overrun_policy": "continue", "lateness_ms": ms, "compute_ms": ms, "steps": 1,
             "overruns": overruns, "resyncs": resyncs, "resync_dropped_ms": 1.0, "real_time_factor": 1.0,
             "start_up_ms": 0.0}
    assert words in describe({"real_time": stats})[0]


def test_a_run_failing_at_its_start_lists_no_time_in_do_step(tmp_path):
    scenario = write_scenario(tmp_path, """
step: 0.01
stop: 1.0
units:
  vehicle:
    builtin: vehicle
    parameters: {rho_p: 0.0}
    inputs: {tau_*: 0.0, F_c_*: 0.0, V_c_*: 0.0, F_m_*: 0.0, M_m_*: 0.0, payload_mass: 0.0}
output: {record: [vehicle.z]}
""")
    result = CliRunner().invoke(main, ["run", str(scenario), "--in-process", "-o", str(tmp_path / "r.csv"),
                                       "--no-progress"])
    assert result.exit_code == 2 and "the run stopped at t = 0 s" in result.output, result.output
    assert "results:" in result.output and "time in doStep" not in result.output
