"""A shortened closed-loop sampling mission, in-process: tracking, pick-up, adaptation, baseline."""
import numpy as np
import pytest

from cosim.scenario import load
from cosim.system import build_system
from mission import run_mission
from conftest import ROOT

pytestmark = pytest.mark.xdist_group("mission")   # one worker: the short mission of `adaptive`, run once

STOP = 45.0     # the 2.25 kg path: approach until 26 s, pause [26, 46] s, pick-up at 31 s


def short_mission(tmp_path, controller="controller"):
    scenario = load(ROOT / "scenarios" / "sampling_2p25kg.yaml")
    scenario.spec.stop = STOP
    scenario.spec.units["controller"].builtin = controller
    result = run_mission(build_system(scenario, mode="in-process"), tmp_path / f"{controller}.csv")
    assert result.complete, result.error
    return result


@pytest.fixture(scope="module")
def adaptive(tmp_path_factory):
    return short_mission(tmp_path_factory.mktemp("adaptive"))


def test_adaptive_mission_tracks_and_absorbs_the_pickup(adaptive):
    m = adaptive.metrics
    assert m["max_heave_error_m"] <= 0.015          # after commissioning, outside the pick-up window
    assert m["max_pitch_error_deg"] <= 0.5
    (pick,) = m["pickups"]
    assert pick["time_s"] == 31.0
    assert pick["peak_heave_deviation_m"] <= 0.08
    assert m["thrusters.time_any_saturated_s"] == 0.0


def test_U16_11_adapts_without_knowing_the_mass(adaptive):
    u16 = np.array(adaptive.rows)[:, adaptive.columns.index("controller.U16_11")]
    assert u16[0] == 0.0                             # no prior information
    assert np.all(np.isfinite(u16)) and u16[-1] > 1.0


def test_adaptive_beats_the_pid_baseline(adaptive, tmp_path):
    pid = short_mission(tmp_path, "pid").metrics
    assert adaptive.metrics["rms_position_error_moving_m"] * 2 <= pid["rms_position_error_moving_m"]
    assert (adaptive.metrics["max_pitch_error_after_commissioning_deg"] * 3
            <= pid["max_pitch_error_after_commissioning_deg"])


def test_closed_loop_through_fmus_equals_in_process(tmp_path, fmu_dir):
    """All five units as FMUs give the in-process result to the last bit (a short stretch)."""
    results = []
    for mode in ("fmu", "in-process"):
        scenario = load(ROOT / "scenarios" / "sampling_1kg.yaml")
        scenario.spec.stop = 8.0
        scenario.spec.events = []
        system = build_system(scenario, mode=mode, fmu_dir=fmu_dir)
        result = run_mission(system, tmp_path / f"{mode}.csv")
        assert result.complete, result.error
        results.append(np.array(result.rows))
    np.testing.assert_allclose(results[0], results[1], rtol=0, atol=1e-12)
    assert np.ptp(results[0][:, 0]) == 8.0


@pytest.mark.slow
def test_plot_writes_the_papers_figures_and_the_path_with_the_pickup_marked(adaptive, tmp_path):
    from mission.figures import plot
    paths = plot(adaptive.output, tmp_path)
    stem = adaptive.output.stem
    names = sorted(p.name.removeprefix(stem + "_") for p in paths if p.suffix == ".png")
    assert names == ["fig2_path.png", "fig3_pickup_zoom.png", "fig3_pitch_heave.png", "fig4_vertical_thrusts.png",
                     "fig5_horizontal_thrusts.png", "fig6_U16_11.png", "path_3d.png"]     # 2.25 kg at 31 s: Fig. 6
    for path in paths:
        if path.suffix == ".png":
            assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000
        else:
            assert path.suffix == ".svg" and path.with_suffix(".png") in paths


def test_figures_of_a_csv_without_the_missions_columns_are_refused_clearly(tmp_path):
    from cosim.errors import CosimError
    from mission.figures import plot
    path = tmp_path / "other.csv"
    path.write_text("time,gain.y\n0.0,1.0\n0.1,2.0\n")
    with pytest.raises(CosimError, match="has none of the columns the figures need"):
        plot(path)
