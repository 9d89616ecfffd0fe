"""Loop delays per exchange scheme, and the export warning for a unit designed for less (cosim/loop_delay.py)."""
from cosim.loop_delay import jacobi_mismatches, loops, steps_around
from cosim.scenario import load
from cosim.system import build_system
from conftest import ROOT


def system_of(name):
    return build_system(load(ROOT / "scenarios" / name), mode="in-process")


def test_the_mission_loop_is_one_step_under_gauss_seidel_and_one_per_link_under_jacobi():
    system = system_of("sampling_1kg_realistic.yaml")
    (loop,) = loops(system)
    assert loop == ("controller", "allocation", "thrusters", "vehicle", "navigation")
    assert steps_around(loop, "gauss-seidel", system.order) == 1
    assert steps_around(loop, "jacobi", system.order) == 5
    reversed_order = list(reversed(system.order))
    assert steps_around(loop, "gauss-seidel", reversed_order) == 4     # every link but one runs backwards


def test_a_gauss_seidel_design_exported_for_jacobi_is_named_with_the_scenario_designed_for_it():
    (mismatch,) = jacobi_mismatches(system_of("sampling_1kg_realistic.yaml"))
    assert mismatch.unit == "controller" and mismatch.designed == 0.1 and mismatch.added == 0.04
    assert mismatch.instead.name == "sampling_1kg_realistic_jacobi.yaml"
    text = mismatch.message("x.yaml")
    assert "100 ms" in text and "40 ms" in text and "sampling_1kg_realistic_jacobi.yaml instead" in text


def test_the_papers_mission_has_no_jacobi_design_beside_it_and_says_what_to_do():
    (mismatch,) = jacobi_mismatches(system_of("sampling_1kg.yaml"))
    assert mismatch.designed == 0.0 and mismatch.added == 0.03 and mismatch.instead is None
    assert "design_latency >= 0.03 s" in mismatch.message("x.yaml")


def test_a_jacobi_scenario_and_a_loop_without_a_design_latency_need_no_warning():
    assert jacobi_mismatches(system_of("sampling_1kg_realistic_jacobi.yaml")) == []
    assert jacobi_mismatches(system_of("sampling_1kg_pid.yaml")) == []       # the PID declares none
