"""An animation of the arm from a results CSV: approach, grasp and retreat (`python -m cosim plot --animate`).

The scene is mission/arm_scene.py's. The window is from 30 s before to 30 s after the first grasp (the whole
run when there is none). `fps` frames per simulated second, played in real time (`fps` frames per second of
video), unless that makes more than `max_frames` frames: then max_frames frames spread over the window,
fewer per simulated second, still played in real time, and the plan says so (`FramePlan.describe`). A GIF
(Pillow, one palette for every frame) or, when ffmpeg is on the PATH, an MP4 (H.264, raw frames piped to
ffmpeg). The object is drawn where the jaws closed on it, and in the jaws while they hold it.
"""
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cosim.errors import CosimError
from cosim.observers.recorder import read_results

from . import arm_run
from .arm_scene import ArmScene

WINDOW = 30.0           # s before and after the first grasp
MAX_FRAMES = 400
FORMATS = ("mp4", "gif")
GIF_TICK = 0.01         # s: a GIF's frame delays are whole hundredths of a second
GIF_MAX_FPS = 50.0      # browsers play a delay under 0.02 s as 0.1 s


def window(run, start=None, stop=None):
    """(start, stop) in s: the given ones, else the first grasp +- WINDOW (the whole run without one),
    within the run."""
    t0, t1 = float(run.t[0]), float(run.t[-1])
    if run.grasps:
        centre = run.grasps[0][0]
        lo, hi = max(t0, centre - WINDOW), min(t1, centre + WINDOW)
    else:
        lo, hi = t0, t1
    lo = lo if start is None else float(start)
    hi = hi if stop is None else float(stop)
    if not (t0 <= lo < hi <= t1):
        raise CosimError(f"the animation window [{lo:g}, {hi:g}] s is not inside the run [{t0:g}, {t1:g}] s "
                         "or is empty", hint="give --start and --stop with start < stop inside the run")
    return lo, hi


@dataclass(frozen=True)
class FramePlan:
    """The frames' times from a start on, as asked (`fps` per simulated second, `asked` frames) or fewer
    when `max_frames` caps them, and the rate they are played at (`played`, frames per second of video)."""
    times: np.ndarray
    fps: float
    asked: int
    max_frames: int
    played: float

    @property
    def rate(self):
        """Frames per simulated second."""
        return (len(self.times) - 1) / (self.times[-1] - self.times[0])

    @property
    def capped(self):
        return len(self.times) < self.asked

    @property
    def speed(self):
        """Times real time the video plays at."""
        return self.played / self.rate

    def describe(self):
        """One line: the frames, their rate, how fast they play, and what was capped and how to lift it."""
        speed = "real time" if abs(self.speed - 1.0) < 0.02 else f"{self.speed:.2f} x real time"
        text = (f"{len(self.times)} frames over {self.times[0]:g}-{self.times[-1]:g} s, {self.rate:.3g} per "
                f"simulated second, played at {self.played:.3g} fps ({speed})")
        if self.capped:
            text += (f"; capped at --max-frames {self.max_frames} (asked {self.fps:g} per simulated second: "
                     f"--max-frames {self.asked})")
        return text


def _playable(rate, fmt):
    """The frame rate nearest `rate` that `fmt` plays exactly: a GIF's delays are whole hundredths of a s."""
    if fmt != "gif":
        return rate
    ticks = round(1.0 / rate / GIF_TICK)
    if ticks < 2:
        raise CosimError(f"a GIF plays at most {GIF_MAX_FPS:g} frames per second, asked {rate:.3g}",
                         hint="lower --fps, or write an MP4 (needs ffmpeg)")
    return 1.0 / (ticks * GIF_TICK)


def frame_times(start, stop, fps, max_frames=MAX_FRAMES, fmt="gif"):
    """The FramePlan of fps frames per simulated second from start to at most stop (the rate a GIF can
    play: `_playable`), at most max_frames (then spread over [start, stop]), played in real time."""
    if fps <= 0:
        raise CosimError(f"frames per second must be > 0, got {fps:g}")
    if max_frames < 2:
        raise CosimError(f"an animation needs at least 2 frames, got --max-frames {max_frames}")
    rate = _playable(fps, fmt)
    asked = max(2, int(np.floor((stop - start) * rate + 1e-6)) + 1)
    if asked <= max_frames:
        return FramePlan(start + np.arange(asked) / rate, float(fps), asked, int(max_frames), rate)
    times = np.linspace(start, stop, max_frames)
    return FramePlan(times, float(fps), asked, int(max_frames), _playable((max_frames - 1) / (stop - start), fmt))


def _format(out, fmt):
    suffix = None if out is None else Path(out).suffix.lower().lstrip(".")
    if suffix in FORMATS:
        if fmt is not None and fmt != suffix:
            raise CosimError(f"the animation {str(out)!r} cannot be written as {fmt!r}", hint=f"name it .{fmt}")
        fmt = suffix
    if fmt is None:
        fmt = "mp4" if shutil.which("ffmpeg") else "gif"
    if fmt not in FORMATS:
        raise CosimError(f"unknown animation format {fmt!r}", hint="mp4 or gif")
    if fmt == "mp4" and not shutil.which("ffmpeg"):
        raise CosimError("an MP4 needs ffmpeg, which is not on the PATH", hint="install ffmpeg, or write a .gif")
    return fmt


def _write_gif(frames, out, plan, first):
    """Frames (arrays) to a GIF: one palette, made from the frames `first` (start, middle, end), for all."""
    from PIL import Image

    palette = Image.fromarray(np.vstack(first)).quantize(256, method=Image.Quantize.MEDIANCUT)
    images = (Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames)
    head = next(images)
    head.save(out, save_all=True, append_images=images, loop=0, duration=round(1000.0 / plan.played),
              optimize=False)


def _write_mp4(frames, out, plan, first):
    """Frames (arrays) piped raw to ffmpeg, H.264 in yuv420p (what players expect)."""
    height, width, _ = first[0].shape
    command = ["ffmpeg", "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24",
               "-s", f"{width}x{height}", "-r", f"{plan.played:.6g}", "-i", "-", "-an", "-vcodec", "libx264",
               "-pix_fmt", "yuv420p", str(out)]
    with subprocess.Popen(command, stdin=subprocess.PIPE, stderr=subprocess.PIPE) as ffmpeg:
        try:
            for frame in frames:
                ffmpeg.stdin.write(frame.tobytes())
            ffmpeg.stdin.close()
        except BrokenPipeError:
            pass
        error = ffmpeg.stderr.read().decode(errors="replace").strip()
    if ffmpeg.returncode:
        raise CosimError(f"ffmpeg could not write {str(out)!r}: {error or 'exit status ' + str(ffmpeg.returncode)}",
                         hint="write a .gif instead (--out NAME.gif)")


WRITERS = {"gif": _write_gif, "mp4": _write_mp4}


def animate(path, out=None, start=None, stop=None, fps=10, fmt=None, max_frames=MAX_FRAMES, arm=None,
            progress=False, plan_out=None):
    """Write the animation of the results CSV `path` and return its path: to `out`, a file named .mp4 or
    .gif, or else a folder (default: beside the CSV), as <stem>_animation.mp4 or .gif. `fmt` "mp4" or
    "gif" forces the format (default: out's suffix, else MP4 when ffmpeg is found). `progress`: a bar over
    the frames on standard error; `plan_out(plan)` is told the FramePlan before the frames are drawn."""
    from tqdm import tqdm

    from fmus.manipulator.data import ArmData

    header, data, _ = read_results(path)
    arm_run.require_arm(header, path)
    run = arm_run.ArmRun(header, data, Path(path).stem)
    arm = ArmData.from_yaml() if arm is None else arm
    fmt = _format(out, fmt)
    if out is None or Path(out).suffix.lower().lstrip(".") not in FORMATS:      # a folder
        out = (Path(out) if out is not None else Path(path).parent) / f"{run.name}_animation.{fmt}"
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    lo, hi = window(run, start, stop)
    plan = frame_times(lo, hi, fps, max_frames, fmt)
    if plan_out is not None:
        plan_out(plan)
    rows = [run.row(t) for t in plan.times]
    spacing = plan.times[1] - plan.times[0]
    scene = ArmScene(run, arm, lo, hi)

    def frame(t, k):
        return scene.render(k, scene.phase(t, k, spacing))

    partial = out.with_name(f"{out.stem}.partial{out.suffix}")       # `out` appears only when complete
    try:
        first = [frame(plan.times[i], rows[i]) for i in (0, len(rows) // 2, -1)]
        with tqdm(total=len(rows), unit="frame", desc=out.name, disable=not progress, leave=False,
                  file=sys.stderr, mininterval=0.5) as bar:
            def frames():
                for t, k in zip(plan.times, rows):
                    yield frame(t, k)
                    bar.update(1)
            WRITERS[fmt](frames(), partial, plan, first)
        partial.replace(out)
    finally:
        scene.close()
        partial.unlink(missing_ok=True)
    return out
