"""The arm's pictures (mission/arm_figures.py, mission/arm_animation.py) from a small synthetic results CSV."""
import os
import sys

import numpy as np
import pytest
from click.testing import CliRunner

from cosim.cli import main
from cosim.errors import CosimError
from cosim.observers.recorder import read_results
from fmus.common.kinematics import R_zyx
from fmus.manipulator.data import ArmData
from fmus.manipulator.kinematics import ArmPose, jaw_ned
from mission import arm_run
from mission import arm_figures as af
from mission.arm_animation import animate, frame_times, window
from mission.figures import plot

PNG = b"\x89PNG\r\n\x1a\n"
POSE = ("x", "y", "z", "phi", "theta", "psi")
GRASP_TIME = 15.0


@pytest.fixture(scope="module")
def arm():
    return ArmData.from_yaml()


def synthetic(arm, grasp=True):
    """(header, data) of 30 s at 0.1 s: the vehicle descends forward pitched and turned a little while the
    arm unfolds; the jaws close on the object at the communication point GRASP_TIME (or never reach it),
    which the arm's outputs show from the next row on."""
    t = np.arange(0.0, 30.0 + 1e-9, 0.1)
    n = len(t)
    eta = np.column_stack((0.1 * t, 0.02 * t, 2.0 + 0.05 * t, 0.02 * np.sin(t), -0.1 + 0.0 * t, 0.2 + 0.01 * t))
    s = np.clip(t / 20.0, 0.0, 1.0)
    q = np.column_stack((np.pi * s, 1.35 - 0.5 * s, 2.85 - 1.4 * s, 0.3 * s))
    ee = np.array([jaw_ned(arm, q[k], eta[k]) for k in range(n)])
    after = t > GRASP_TIME + 0.05          # the jaws close at GRASP_TIME: the rows after it show the grasp
    grasped = (after & grasp).astype(float)
    distance = np.where(after, 0.0 if grasp else 0.05, -1.0)
    wrench = np.column_stack((np.sin(t), np.cos(t), 5 + 5 * grasped, 0.1 * t, -0.2 * t, 0.0 * t))
    columns = {"time": t}
    columns.update({f"reference.{p}_r": eta[:, i] + 0.001 for i, p in enumerate(POSE)})
    columns.update({f"vehicle.{p}": eta[:, i] for i, p in enumerate(POSE)})
    columns.update({f"manipulator.{w}": wrench[:, i] for i, w in enumerate(arm_run.WRENCH)})
    columns.update({f"manipulator.q_{j + 1}": q[:, j] for j in range(4)})
    columns.update({f"manipulator.tau_{j + 1}": 0.1 * q[:, j] for j in range(4)})
    columns.update({f"manipulator.ee_{c}": ee[:, i] for i, c in enumerate("xyz")})
    columns.update({"manipulator.held_mass": 1.0 * grasped, "manipulator.grasped": grasped,
                    "manipulator.grasp_distance": distance})
    return list(columns), np.column_stack(list(columns.values()))


def write_csv(path, header, data):
    """A plain CSV with `time` first, as read_results reads it (no sidecar)."""
    np.savetxt(path, data, delimiter=",", header=",".join(header), comments="", fmt="%.17g")
    return path


@pytest.fixture()
def results(tmp_path, arm):
    return write_csv(tmp_path / "arm_run.csv", *synthetic(arm))


def test_the_synthetic_csv_reads_back(results):
    header, data, meta = read_results(results)
    assert header[0] == "time" and data.shape == (301, len(header)) and meta == {}
    assert arm_run.has_arm(header)


def test_the_two_figures_are_written_as_png_and_svg(results, tmp_path):
    written = af.plot_arm(results, tmp_path / "figs")
    assert [p.name for p in written] == [f"arm_run_{name}.{fmt}" for name in ("arm_joints_wrench", "flight_path_3d")
                                         for fmt in ("png", "svg")]
    for p in written[::2]:
        assert p.read_bytes()[:8] == PNG and p.stat().st_size > 10_000


@pytest.mark.slow
def test_figures_plot_adds_the_arm_figures(results, tmp_path):
    names = [p.name for p in plot(results, tmp_path)]
    assert "arm_run_arm_joints_wrench.png" in names and "arm_run_flight_path_3d.png" in names
    assert "arm_run_fig3_pitch_heave.png" in names       # the paper's figures as before


def test_the_polyline_ends_at_the_forward_kinematics_jaw_in_ned(arm):
    q, eta = np.array([2.0, 0.9, 1.6, 0.4]), np.array([1.0, -2.0, 3.0, 0.1, -0.2, 0.7])
    pose = ArmPose(arm, q)
    R = R_zyx(0.1, -0.2, 0.7)
    chain = af.arm_polyline_ned(arm, q, eta)
    assert chain.shape == (5, 3)
    np.testing.assert_allclose(chain[-1], eta[:3] + R @ pose.p_jaw, atol=1e-12)
    np.testing.assert_allclose(chain[0], eta[:3] + R @ arm.mount_r, atol=1e-12)
    np.testing.assert_allclose(chain[1:4], eta[:3] + pose.point[1:] @ R.T, atol=1e-12)
    base = af.arm_base_ned(arm, q, eta)
    np.testing.assert_allclose(base[1], eta[:3] + R @ pose.to_vehicle(0, arm.cyl_end[0]), atol=1e-12)


def test_the_drawn_arm_is_the_forward_kinematics(arm):
    """The 3D figure's arm line at every instant drawn, the grasp among them, ends at the FK jaw in NED
    (and so at the recorded jaw centre ee_*)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    header, data = synthetic(arm)
    run = arm_run.ArmRun(header, data, "arm_run")
    fig = af.flight_path_figure(run, arm)
    try:
        lines = {a.get_gid(): a for a in fig.axes[0].get_lines() if (a.get_gid() or "").startswith("arm:")}
        grasp_row = run.row(GRASP_TIME)
        assert f"arm:{grasp_row}" in lines and 6 <= len(lines) <= 8
        for gid, line in lines.items():
            k = int(gid.split(":")[1])
            xyz = np.array(line.get_data_3d(), dtype=float).T
            eta = data[k, [header.index(f"vehicle.{p}") for p in POSE]]
            q = data[k, [header.index(f"manipulator.q_{j}") for j in range(1, 5)]]
            expected = eta[:3] + R_zyx(*eta[3:]) @ ArmPose(arm, q).p_jaw
            np.testing.assert_allclose(xyz[-1], expected, atol=1e-12)
            ee = data[k, [header.index(f"manipulator.ee_{c}") for c in "xyz"]]
            np.testing.assert_allclose(xyz[-1], ee, atol=1e-9)
    finally:
        plt.close(fig)


def test_the_object_is_where_the_jaws_closed_or_missed(arm):
    header, data = synthetic(arm)
    run = arm_run.ArmRun(header, data)
    k, where, held = run.object_position()
    assert held and run.t[k] == pytest.approx(GRASP_TIME)
    np.testing.assert_allclose(where, data[k, [header.index(f"manipulator.ee_{c}") for c in "xyz"]])
    assert run.grasps == [(pytest.approx(GRASP_TIME), 1.0)]
    header, data = synthetic(arm, grasp=False)
    k, where, held = arm_run.ArmRun(header, data).object_position()
    assert not held and data[k, 0] == pytest.approx(GRASP_TIME)


def test_the_animation_window_and_frames(arm):
    run = arm_run.ArmRun(*synthetic(arm))
    assert window(run) == (0.0, pytest.approx(30.0))                  # 15 s +- 30 s, within the run
    assert window(run, start=10.0, stop=12.0) == (10.0, 12.0)
    capped, asked = frame_times(0.0, 60.0, 10), frame_times(10.0, 12.0, 10)
    assert len(asked.times) == 21 and asked.rate == pytest.approx(10.0) and not asked.capped
    assert asked.describe() == "21 frames over 10-12 s, 10 per simulated second, played at 10 fps (real time)"
    # 601 frames asked, 400 allowed: fewer per simulated second, still played in real time, and said so
    assert len(capped.times) == 400 and capped.capped and capped.rate == pytest.approx(399 / 60.0)
    assert capped.played == pytest.approx(100 / 15) and capped.speed == pytest.approx(1.0, abs=0.01)
    assert capped.describe().endswith("(real time); capped at --max-frames 400 (asked 10 per simulated "
                                      "second: --max-frames 601)")
    gif, mp4 = frame_times(0.0, 1.0, 8), frame_times(0.0, 1.0, 8, fmt="mp4")
    assert gif.rate == gif.played == pytest.approx(1 / 0.12) and len(gif.times) == 9    # a GIF's delay: 1/100 s
    assert mp4.rate == mp4.played == 8.0 and len(mp4.times) == 9
    with pytest.raises(CosimError, match="at most 50 frames per second"):
        frame_times(0.0, 1.0, 80)
    with pytest.raises(CosimError, match="window"):
        window(run, start=20.0, stop=10.0)


def test_animate_writes_a_gif(results, tmp_path):
    from PIL import Image

    plans = []
    out = animate(results, tmp_path / "anim", start=14.5, stop=15.4, fps=10, fmt="gif", plan_out=plans.append)
    assert out == tmp_path / "anim" / "arm_run_animation.gif"
    assert out.read_bytes()[:4] == b"GIF8" and [p.name for p in out.parent.iterdir()] == [out.name]
    with Image.open(out) as gif:
        assert gif.n_frames == 10 == len(plans[0].times) and gif.info["duration"] == 100    # 10 fps, real time
        gif.seek(9)
        last = np.asarray(gif.convert("RGB"))
    # the jaws hold the object after the grasp: the orange of the object is drawn in the last frame
    orange = np.all(np.abs(last.astype(int) - (255, 127, 14)) < 40, axis=2)
    assert orange.sum() > 50


def test_an_mp4_is_piped_to_ffmpeg_whole_frames_at_the_played_rate(results, tmp_path, monkeypatch):
    """A stand-in ffmpeg on the PATH records its arguments and counts the bytes it is given."""
    fake = tmp_path / "bin" / "ffmpeg"
    fake.parent.mkdir()
    fake.write_text(f"#!{sys.executable}\nimport sys, pathlib\n"
                    "data = sys.stdin.buffer.read()\n"
                    "pathlib.Path(sys.argv[-1]).write_text(' '.join(sys.argv[1:]) + '\\n' + str(len(data)))\n")
    fake.chmod(0o755)
    monkeypatch.setenv("PATH", f"{fake.parent}{os.pathsep}{os.environ['PATH']}")
    out = animate(results, tmp_path / "out", start=14.0, stop=15.0, fps=5)          # ffmpeg found: MP4
    assert out.name == "arm_run_animation.mp4"
    arguments, size = out.read_text().splitlines()
    assert "-s 1100x560 -r 5 -i -" in arguments and "-pix_fmt yuv420p" in arguments
    assert int(size) == 6 * 1100 * 560 * 3                      # 6 whole RGB frames


def test_a_failing_ffmpeg_leaves_no_file_and_says_so(results, tmp_path, monkeypatch):
    fake = tmp_path / "bin" / "ffmpeg"
    fake.parent.mkdir()
    fake.write_text("#!/bin/sh\necho 'Unknown encoder libx264' >&2\nexit 1\n")
    fake.chmod(0o755)
    monkeypatch.setenv("PATH", f"{fake.parent}{os.pathsep}{os.environ['PATH']}")
    with pytest.raises(CosimError, match="ffmpeg could not write .*Unknown encoder libx264") as err:
        animate(results, tmp_path / "out", start=14.0, stop=15.0, fps=5)
    assert "hint: write a .gif" in str(err.value) and list((tmp_path / "out").iterdir()) == []


def test_a_csv_without_the_arm_gets_a_clear_error(tmp_path, arm):
    header, data = synthetic(arm)
    keep = [i for i, name in enumerate(header) if not name.startswith("manipulator.")]
    plain = write_csv(tmp_path / "no_arm.csv", [header[i] for i in keep], data[:, keep])
    for make in (af.plot_arm, animate):
        with pytest.raises(CosimError, match="no arm to draw") as err:
            make(plain)
        assert "manipulator.q_1" in str(err.value) and "hint:" in str(err.value)
    names = [p.name for p in plot(plain, tmp_path)]                   # the paper's figures still drawn
    assert "no_arm_fig3_pitch_heave.png" in names and "no_arm_path_3d.png" in names     # the path without the arm
    assert not any("joints" in n or "flight_path_3d" in n for n in names)
    result = CliRunner().invoke(main, ["plot", "--animate", str(plain)])
    assert result.exit_code == 2, result.output
    assert "error:" in result.output and "no arm to draw" in result.output and "Traceback" not in result.output


def test_the_cli_writes_the_animation(results, tmp_path):
    result = CliRunner().invoke(main, ["plot", "--animate", "--fps", "5", "--start", "14", "--stop", "15",
                                       "--out", str(tmp_path / "out"), str(results)])
    assert result.exit_code == 0, result.output
    written = result.output.split("animation:")[1].strip()
    assert written.startswith(str(tmp_path / "out" / "arm_run_animation."))
    assert "6 frames over 14-15 s, 5 per simulated second, played at 5 fps (real time)" in result.output
    assert (tmp_path / "out").is_dir() and any((tmp_path / "out").iterdir())
