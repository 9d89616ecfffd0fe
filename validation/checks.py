"""Checks of a trial's data before it is scored: motion-capture flips, gaps, duplicated trials, the arm's
start, and the alignment of the authors' simulation. Each finding also comes as a short line a report
can print (`flags`, `duplicate_flags`).

A flip is where the tracked attitude jumps: the rotation between consecutive quaternions,
    angle = 2 acos |q_k . q_k+1|,
exceeds `jump_deg` within one sample, and the samples after it stay more than `jump_deg` from the last
good one (q_k) until one comes back within; or where |roll| or |pitch| leaves `band_deg` (the vehicle,
thrusters off, only tilts as far as the arm's moves pull it: at most 18 deg on the dev trials).
"""
import numpy as np

from .frames import quat_to_euler
from .joints import MODEL_AXES

JUMP_DEG = 20.0
BAND_DEG = 45.0
GAP_FACTOR = 10.0
MOTION_RAD = 0.01
DUPLICATE_CORRELATION = 0.999
DUPLICATE_OVERLAP = 0.8         # of the shorter log
_GRID = 20.0                    # Hz, joint logs resampled for the duplicate search


def _unit(q):
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def _angle_deg(a, b):
    """Rotation angles (deg) between unit quaternions a and b: 2 acos |a . b|."""
    return np.degrees(2 * np.arccos(np.clip(np.abs(np.sum(a * b, axis=-1)), 0.0, 1.0)))


def flipped_samples(t, quat, jump_deg=JUMP_DEG, band_deg=BAND_DEG):
    """Mask (N,) of the motion-capture samples inside a flip (module docstring)."""
    q = _unit(np.asarray(quat, float))
    bad = np.any(np.abs(np.degrees(quat_to_euler(q)[:, :2])) > band_deg, axis=1)
    jumps = np.nonzero(_angle_deg(q[1:], q[:-1]) > jump_deg)[0]
    k_end = -1
    for k in jumps:
        if k < k_end or bad[k]:
            continue
        back = np.nonzero(_angle_deg(q[k + 1:], q[k]) < jump_deg)[0]
        k_end = k + 1 + (back[0] if len(back) else len(q) - k - 1)
        bad[k + 1:k_end] = True
    return bad


def _runs(mask):
    """(first, last) indices of each run of True in mask."""
    edges = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    return list(zip(np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0] - 1))


def detect_flips(trial, jump_deg=JUMP_DEG, band_deg=BAND_DEG):
    """[(t_start, t_end, kind, size_deg)] of the mocap's flips: s (the first and last flipped samples),
    kind 'roll' or 'pitch', whichever zyx angle moved more, size_deg its largest change from the last good
    sample before (FLU and FRD angles change alike; the yaw, in the pool's arbitrary frame, swings with
    either and is not named)."""
    m = trial.mocap
    bad = flipped_samples(m.t, m.quat, jump_deg, band_deg)
    euler = np.degrees(quat_to_euler(_unit(m.quat)))
    flips = []
    for i, j in _runs(bad):
        ref = euler[i - 1] if i > 0 else euler[j + 1] if j + 1 < len(euler) else np.zeros(3)
        change = np.max(np.abs((euler[i:j + 1] - ref + 180.0) % 360.0 - 180.0), axis=0)
        axis = int(np.argmax(change[:2]))
        flips.append((float(m.t[i]), float(m.t[j]), ("roll", "pitch")[axis], float(change[axis])))
    return flips


def clean_span(trial, flips=None):
    """(t_start, t_end), s: the longest stretch of the mocap log between good samples with no flip in it."""
    t = trial.mocap.t
    flips = detect_flips(trial) if flips is None else flips
    bounds = [t[0]]
    for a, b, _, _ in flips:
        bounds += [t[t < a][-1] if np.any(t < a) else t[0], t[t > b][0] if np.any(t > b) else t[-1]]
    bounds.append(t[-1])
    spans = [(bounds[i], bounds[i + 1]) for i in range(0, len(bounds), 2)]
    start, end = max(spans, key=lambda s: s[1] - s[0])
    return float(start), float(end)


def detect_gaps(times, factor=GAP_FACTOR):
    """[(t_before, t_after)], s, where a step of `times` exceeds factor x its median step."""
    t = np.asarray(times, float)
    dt = np.diff(t)
    k = np.nonzero(dt > factor * np.median(dt))[0]
    return [(float(t[i]), float(t[i + 1])) for i in k]


def motion_start(trial, threshold=MOTION_RAD):
    """The first time (s, trial clock) any joint (axis_a..axis_e) is more than `threshold` rad from its
    first recorded value; None if none ever is."""
    j = trial.joints
    moved = np.nonzero(np.any(np.abs(j.pos - j.pos[0]) > threshold, axis=1))[0]
    return float(j.t[moved[0]]) if len(moved) else None


def arm_start(trial):
    """The metadata's start_time (s, trial clock), None for a baseline."""
    return trial.start_time


def authors_sim_offset(trial, search=12.0, step=0.01):
    """(shift, rms): the shift (s) with t_trial = time_secs - shift that best lays the authors' axis_b..e
    columns on the recorded joint positions (searched over +-search s in `step`s, then refined tenfold
    until 1e-4 s), and the RMS residual (rad) there; None without an authors' simulation."""
    sim, j = trial.authors_sim, trial.joints
    if sim is None:
        return None
    axes = list(MODEL_AXES)

    def rms(shift):
        t = sim.t - shift
        ok = (t >= j.t[0]) & (t <= j.t[-1])
        recorded = np.column_stack([np.interp(t[ok], j.t, j.pos[:, a]) for a in axes])
        return float(np.sqrt(np.mean((recorded - sim.pos[ok][:, axes]) ** 2)))

    best = min(np.arange(-search, search + step / 2, step), key=rms)
    while step > 1e-4:
        best = min(best + np.linspace(-step, step, 21), key=rms)
        step /= 10
    return float(best), rms(best)


def _joint_signal(trial):
    j = trial.joints
    t = np.arange(j.t[0], j.t[-1], 1.0 / _GRID)
    return np.column_stack([np.interp(t, j.t, j.pos[:, a]) for a in MODEL_AXES])


def _best_shift_correlation(a, b):
    """(lag, r): the lag (samples, b later) maximising the correlation of a and b over their overlap, and
    that Pearson correlation of every column together (means removed per column)."""
    n = len(a) + len(b) - 1
    fa, fb = np.fft.rfft(a - a.mean(0), n, axis=0), np.fft.rfft(b - b.mean(0), n, axis=0)
    cross = np.fft.irfft(np.sum(fa * np.conj(fb), axis=1), n)
    lag = int(np.argmax(cross))
    lag = lag - n if lag >= len(a) else lag     # a[k + lag] ~ b[k]
    x, y = (a[lag:], b) if lag >= 0 else (a, b[-lag:])
    m = min(len(x), len(y))
    x, y = x[:m] - x[:m].mean(0), y[:m] - y[:m].mean(0)
    denominator = np.sqrt(np.sum(x * x) * np.sum(y * y))
    return lag, float(np.sum(x * y) / denominator) if denominator > 0 else 0.0


def detect_duplicates(trials, correlation=DUPLICATE_CORRELATION, overlap=DUPLICATE_OVERLAP):
    """[(id_a, id_b, shift, r)] of trials whose joint logs coincide after a time shift: the correlation r
    of their joint positions (q_1..q_4 on a 20 Hz grid, at the best shift) above `correlation` over an
    overlap of at least `overlap` of the shorter log (a copy may be cut differently: 003-0-test is 003-1
    with 1 s more at its start); shift (s) is t_b - t_a of the same motion. Still arms (baselines) have
    nothing to correlate and are never paired."""
    signals = [_joint_signal(tr) for tr in trials]
    found = []
    for i in range(len(trials)):
        for k in range(i + 1, len(trials)):
            a, b = trials[i].joints.t, trials[k].joints.t
            lag, r = _best_shift_correlation(signals[i], signals[k])
            shared = min(len(signals[i]) - max(lag, 0), len(signals[k]) + min(lag, 0))
            if r > correlation and shared >= overlap * min(len(signals[i]), len(signals[k])):
                shift = (b[0] - a[0]) - lag / _GRID
                found.append((trials[i].id, trials[k].id, float(shift), r))
    return found


def duplicate_flags(duplicates):
    """One line a duplicate, e.g. "003-1 and 003-0-test are one recording (joints r = 1.00000, shifted
    3.00 s)": which is the copy, the data cannot tell."""
    return [f"{a} and {b} are one recording (joints r = {r:.5f}, shifted {shift:.2f} s)"
            for a, b, shift, r in duplicates]


def flags(trial):
    """Short lines for a report: each flip with the span scored, each mocap gap over 0.25 s, and how far
    the first joint motion is from the metadata's start_time."""
    lines = []
    flips = detect_flips(trial)
    if flips:
        start, end = clean_span(trial, flips)
        lines += [f"{trial.id}: mocap flip at {a:.2f}-{b:.2f} s ({kind} jump {size:.0f} deg): "
                  f"scored on {start:.2f}-{end:.2f} s" for a, b, kind, size in flips]
    if trial.mocap.dropped:
        lines.append(f"{trial.id}: {trial.mocap.dropped} mocap rows with an empty cell left out")
    for name, log in (("mocap", trial.mocap), ("joint", trial.joints), ("imu", trial.imu)):
        lines += [f"{trial.id}: {name} gap {a:.2f}-{b:.2f} s ({b - a:.2f} s)"
                  for a, b in detect_gaps(log.t) if b - a > 0.25]
    moved = motion_start(trial)
    if trial.metadata.get("no_metadata"):
        lines.append(f"{trial.id}: no metadata: the arm's start taken from its joint log, "
                     + (f"{moved:.2f} s" if moved is not None else "never (still)"))
    elif trial.start_time is not None and moved is not None:
        lines.append(f"{trial.id}: arm moves at {moved:.2f} s, metadata start_time {trial.start_time:.2f} s "
                     f"({moved - trial.start_time:+.2f} s)")
    return lines
