"""The paper's figures (mission/figures.py, thrust_figures.py, path_figures.py, run_info.py) from short
in-process runs of the shipped scenarios: facts about what is drawn, not pixels."""
import json

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from conftest import ROOT
from cosim.cli import main
from cosim.errors import CosimError
from cosim.runner import run_system
from cosim.scenario import ScenarioSpec, load
from cosim.system import build_system
from mission import figures, style, thrust_figures as tf
from mission.run_info import RunInfo, pickup_label

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("plots_figures")]
STOP, PICKUP = 8.0, 4.0         # s: a short run with the pick-up moved inside it


def short_run(folder, scenario):
    """The scenario for STOP s with its pick-up at PICKUP s, recorded (with its sidecar) into folder."""
    loaded = load(ROOT / "scenarios" / f"{scenario}.yaml")
    spec = loaded.spec.model_dump()
    spec["stop"] = STOP
    spec["events"][0]["at"] = PICKUP
    loaded.spec = ScenarioSpec.model_validate(spec)
    result = run_system(build_system(loaded, mode="in-process"), folder / f"{scenario}.csv")
    assert result.complete, result.error
    return result.output


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("runs")
    return {name: short_run(folder, name) for name in ("sampling_1kg", "sampling_1kg_pid", "sampling_1kg_realistic")}


@pytest.fixture(scope="module")
def written(runs, tmp_path_factory):
    out = tmp_path_factory.mktemp("figures")
    return out, figures.plot(runs["sampling_1kg"], out)


def test_the_sidecar_names_the_units_builtins_and_parameters(runs):
    meta = json.loads(runs["sampling_1kg_realistic"].with_suffix(".meta.json").read_text())
    assert meta["units"]["controller"]["builtin"] == "controller"
    assert meta["units"]["navigation"]["parameters"] == {"preset": "bluerov2", "latency": 0.05, "seed": 1}


def test_the_titles_say_controller_scenario_and_navigation(runs):
    adaptive, pid, real = (RunInfo.load(runs[n]) for n in ("sampling_1kg", "sampling_1kg_pid",
                                                            "sampling_1kg_realistic"))
    assert adaptive.subtitle() == "adaptive controller, sampling_1kg, ideal navigation"
    assert pid.subtitle() == "PID controller, sampling_1kg_pid, ideal navigation"
    assert real.subtitle() == "adaptive controller, sampling_1kg_realistic, bluerov2 navigation, 50 ms latency"
    assert adaptive.pickups == [(PICKUP, 1.0)] and pickup_label(71.0, 1.0) == "pick-up 1 kg at 71 s"


def test_without_a_sidecar_the_columns_tell_the_controller(runs, tmp_path):
    csv = tmp_path / "bare.csv"
    csv.write_bytes(runs["sampling_1kg"].read_bytes())
    assert RunInfo.load(csv).controller == "adaptive" and RunInfo.load(csv).scenario == "bare"


def test_every_figure_is_written_as_png_and_svg_at_200_dpi(written):
    out, paths = written
    names = {p.name for p in paths}
    for figure in ("fig2_path", "path_3d", "fig3_pitch_heave", "fig3_pickup_zoom", "fig4_vertical_thrusts",
                   "fig5_horizontal_thrusts", "U16_11"):
        assert {f"sampling_1kg_{figure}.png", f"sampling_1kg_{figure}.svg"} <= names, figure
    for png in out.glob("*.png"):
        with Image.open(png) as image:
            assert image.info["dpi"] == pytest.approx((style.DPI, style.DPI), abs=0.01)
    for svg in out.glob("*.svg"):
        assert svg.read_text().lstrip().startswith("<?xml") and "<svg" in svg.read_text()


def test_the_1kg_run_is_not_called_the_papers_fig6(runs):
    run = RunInfo.load(runs["sampling_1kg"])
    assert not figures.is_paper_fig6(run)
    with style.styled():
        fig = figures.u16_figure(run)
    title = fig.axes[0].get_title(loc="left")
    style.pyplot().close(fig)
    assert "the paper's Fig. 6 is 2.25 kg at 31 s" in title and "pick-up 1 kg at 4 s" in title
    assert not title.startswith("Fig. 6")


def test_the_error_axes_hold_actual_minus_reference(runs):
    run = RunInfo.load(runs["sampling_1kg"])
    with style.styled():
        fig = figures.tracking_figure(run)
    pitch, e_pitch, heave, e_heave = fig.axes
    col = {n: run.data[:, run.header.index(n)] for n in ("vehicle.z", "reference.z_r", "vehicle.theta",
                                                          "reference.theta_r")}
    np.testing.assert_allclose(_line(e_heave, "actual -").get_ydata(),
                               100.0 * (col["vehicle.z"] - col["reference.z_r"]), atol=1e-12)
    np.testing.assert_allclose(_line(e_pitch, "actual -").get_ydata(),
                               np.degrees(col["vehicle.theta"] - col["reference.theta_r"]), atol=1e-12)
    assert e_heave.get_ylabel() == "error [cm]" and e_pitch.get_ylabel() == "error [deg]"
    assert "adaptive controller, sampling_1kg, ideal navigation" in pitch.get_title(loc="left")
    assert [t.get_text() for t in heave.get_legend().get_texts()][-1] == "pick-up 1 kg at 4 s"
    style.pyplot().close(fig)


def _line(ax, prefix):
    return next(line for line in ax.get_lines() if line.get_label().startswith(prefix))


def test_the_zoom_spans_5_s_before_to_10_s_after_the_first_pickup():
    t = np.arange(0.0, 100.0 + 1e-9, 0.1)[:, None]
    events = [{"variable": "payload_mass", "time": time, "value": 1.0} for time in (71.0, 90.0)]
    assert figures.zoom_window(RunInfo(["time"], t, {"events": events})) == (66.0, 81.0)
    assert figures.zoom_window(RunInfo(["time"], t, {"events": events[:0]})) is None
    early = [{"variable": "payload_mass", "time": 3.0, "value": 1.0}]
    assert figures.zoom_window(RunInfo(["time"], t, {"events": early})) == (0.0, 13.0)      # within the run


def test_coinciding_pairs_are_found_and_others_are_not():
    t = np.linspace(0.0, 10.0, 1001)
    base = np.sin(t)
    later = np.where(t < 7.0, base, base + 0.5)                         # differs from t = 7 s
    other = np.cos(t)
    sets = tf.coincidences(t, np.column_stack([base, base.copy(), later, other]), (1, 2, 3, 4))
    assert sets == [((1, 2, 3), pytest.approx(7.0))]
    assert tf.coincidences(t, np.column_stack([base, base + 1e-3]), (5, 6)) == []
    assert tf.coincidences(t, np.column_stack([base, base + 1e-9]), (5, 6)) == [((5, 6), None)]


def test_the_thrust_figures_pair_the_symmetric_thrusters(runs):
    run = RunInfo.load(runs["sampling_1kg"])
    forces = np.column_stack([run.find(f"f_{i}") for i in tf.VERTICAL])
    assert tf.coincidences(run.t, forces, tf.VERTICAL) == [((5, 6), None), ((7, 8), None)]   # no turn yet
    with style.styled():
        fig = tf.thrust_figure(run, tf.VERTICAL, "Fig. 4: vertical thrusts")
    ax, layout = fig.axes
    styles = {line.get_label().split()[0]: (line.get_linestyle(), line.get_linewidth()) for line in ax.get_lines()}
    assert styles["f_5"] != styles["f_6"] and styles["f_7"] != styles["f_8"]
    assert any("f_5 = f_6 over the whole run" in text.get_text() for text in layout.texts)
    assert {t.get_text() for t in layout.texts} >= {"T5", "T6", "T7", "T8"}
    style.pyplot().close(fig)


def test_fig2s_time_labels_sit_beneath_the_outlines_without_touching_them(runs):
    from matplotlib.collections import LineCollection
    from matplotlib.text import Annotation
    from mission import path_figures

    run = RunInfo.load(runs["sampling_1kg"])
    with style.styled():
        fig = path_figures.vertical_plane_figure(run)
    ax = fig.axes[0]
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    outlines = [c for c in ax.collections if isinstance(c, LineCollection)]
    labels = [t for t in ax.texts if isinstance(t, Annotation)]
    assert len(outlines) == 9 and [t.get_text() for t in labels] == ["0, 1, 2, 3, 4, 5, 6, 7, 8 s"]   # 8 s: one spot
    for label in labels:
        text = label.get_window_extent(renderer)
        for outline in outlines:                                # the label's top below every outline above it
            points = ax.transData.transform(np.vstack(outline.get_segments()))
            if points[:, 0].min() < (text.x0 + text.x1) / 2 < points[:, 0].max():
                assert text.y1 < points[:, 1].min()
    style.pyplot().close(fig)


def test_the_layout_is_drawn_only_for_the_projects_bank_and_as_the_scenario_placed_it(runs):
    run = RunInfo.load(runs["sampling_1kg"])

    def drawn(meta):
        variant = RunInfo(run.header, run.data, meta, run.name)
        with style.styled():
            fig = tf.thrust_figure(variant, tf.VERTICAL, "Fig. 4: vertical thrusts")
        ax, layout = fig.axes
        texts, labels = [t.get_text() for t in layout.texts], [line.get_label() for line in ax.get_lines()]
        style.pyplot().close(fig)
        return texts, labels

    texts, labels = drawn(run.meta)
    assert "T5" in texts and "f_5 (T5 front stbd)" in labels
    vendor = json.loads(json.dumps(run.meta))
    vendor["units"]["thrusters"].update(builtin=None, source="vendor/ThrusterBank.fmu")
    for meta, why in ((vendor, "'thrusters' is ThrusterBank.fmu,\nnot the project's bank"),
                      ({}, "the run has no sidecar")):
        texts, labels = drawn(meta)
        assert not any(t.startswith("T") and t[1:].isdigit() for t in texts)        # no thruster drawn
        assert any(why in t and "layout not drawn" in t for t in texts), texts
        assert "f_5" in labels and not any("front" in label for label in labels)
    moved = json.loads(json.dumps(run.meta))
    moved["units"]["thrusters"]["parameters"] = {"r[*,2]": 0.2, "r[6,2]": -0.2}    # T5, T7, T8 to starboard
    layout = tf.bank_layout(RunInfo(run.header, run.data, moved, run.name), "thrusters")
    assert [tf.place(layout, i) for i in tf.VERTICAL] == ["front stbd", "front port", "rear stbd", "rear stbd"]
    assert run.unit_of("f_5") == "thrusters" and tf.bank_layout(RunInfo(run.header, run.data), "thrusters") is None


def test_a_ringing_burst_is_found_with_what_the_reference_does():
    t = np.arange(0.0, 60.0, 0.01)
    forces = np.column_stack([np.sin(0.1 * t) + np.where((t > 40) & (t < 45), 0.5 * np.sin(2 * np.pi * 5 * t), 0.0)])
    found = tf.bursts(t, forces, pickups=[(10.0, 1.0)])
    assert [(start, stop) for start, stop, _ in found] == [(40.0, 45.0)]
    assert tf.frequency(t, forces, 40.0, 45.0) == pytest.approx(5.0, abs=0.3)
    assert tf.bursts(t, forces, pickups=[(40.0, 1.0)]) == []            # a pick-up's own ringing
    header = ["time"] + [f"reference.{n}_r_dot" for n in ("x", "y", "z", "theta", "psi")]
    psi_rate = np.where((t > 30) & (t < 50), 0.2, 0.0)
    data = np.column_stack([t, 0 * t, 0 * t, 0 * t, 0 * t, psi_rate])
    assert tf.reference_phase(RunInfo(header, data), 40.0, 45.0) == "turn on the spot (yaw rate up to 0.20 rad/s)"


def test_compare_overlays_two_runs_by_controller(runs, tmp_path):
    result = CliRunner().invoke(main, ["plot", "--compare", str(runs["sampling_1kg"]), str(runs["sampling_1kg_pid"]),
                                       "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    for fmt in style.FORMATS:
        assert (tmp_path / f"compare_sampling_1kg_vs_sampling_1kg_pid.{fmt}").is_file()
    with style.styled():
        fig = figures.compare_figure(RunInfo.load(runs["sampling_1kg"]), RunInfo.load(runs["sampling_1kg_pid"]))
    labels = [line.get_label() for line in fig.axes[0].get_lines()]
    assert "adaptive (sampling_1kg)" in labels and "PID (sampling_1kg_pid)" in labels
    assert "adaptive against PID" in fig.axes[0].get_title(loc="left")
    style.pyplot().close(fig)


def test_compare_needs_the_tracking_columns(runs, tmp_path):
    header, data = ["time", "vehicle.z"], np.column_stack([np.arange(3.0), np.zeros(3)])
    bare = tmp_path / "bare.csv"
    np.savetxt(bare, data, delimiter=",", header=",".join(header), comments="")
    with pytest.raises(CosimError, match="lacks the column") as err:
        figures.compare(runs["sampling_1kg"], bare, tmp_path)
    assert "*.theta_r" in str(err.value) and "hint:" in str(err.value)
    result = CliRunner().invoke(main, ["plot", "--compare", str(runs["sampling_1kg"]), str(bare)])
    assert result.exit_code != 0 and "error:" in result.output and "Traceback" not in result.output
