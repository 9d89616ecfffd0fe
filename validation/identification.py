"""Identification of the vehicle's uncertain parameters from the development trials (issue 28 item 6),
in two stages.

1. Statics (statics.py): the centre of buoyancy (x_B, y_B, z_B) and the zero of the arm's base joint
   from the trials' still windows, where the trim in closed form must match the mean measured attitude;
   scipy's least_squares, a second.
2. Dynamics: rotational damping (K_p, K_|p|p, M_q, M_|q|q), added inertia (K_pdot, M_qdot), the heave
   damping Z_|w|w and the displaced volume V (the net buoyancy) from replays of the whole trials, the
   statics held. Z_w and Z_wdot keep the data file's values: at the trials' heave speeds
   (0.01-0.1 m/s) the three heave terms are not separable (fitted together, Z_|w|w moved by 100 %
   between folds);
   then stage 1 once more with the new V.

The dynamic model is the validation's own: every residual comes from replaying a trial through the
master (run.py), so what is fitted is what `validate` scores. Residuals, per trial, sampled at RATE_HZ
over the scored span:
    r = [theta - theta_m (deg); phi - phi_m (deg); ((z - z0) - (z_m - z_m0)) / HEAVE_SCALE]
(each error in units of its target, issue 28: 1 deg of attitude weighs as much as HEAVE_SCALE m of
heave), each trial's block scaled by sqrt(n_mean / n_trial) so that every trial counts once, as the
report's means count them. scipy's least_squares (trust region reflective, the bounds below) with a
forward-difference Jacobian whose columns are replayed in parallel.

Confidence intervals: the residuals of one trial are correlated in time, so the covariance is the
cluster-robust sandwich over trials (Liang & Zeger 1986),
    C = G/(G-1) (J^T J)^-1 [sum_g J_g^T r_g r_g^T J_g] (J^T J)^-1,
G the number of trials, 95 % intervals +-1.96 sqrt(C_ii); the ordinary s^2 (J^T J)^-1 is printed beside.
Leave-one-family-out: for each trajectory family F the fit without it (the statics refitted exactly; the
dynamics by one Gauss-Newton step from the full estimate, theta_-F = theta - (J_-F^T J_-F)^-1 J_-F^T r_-F,
a linearisation), then F's trials replayed with it and scored: the error on trials the fit never saw, and
how far the estimates move.
"""
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from .statics import STATIC

RATE_HZ = 5.0
HEAVE_SCALE = 0.08          # m per deg: the targets' ratio (heave RMSE 0.08 m, attitude RMSE 1 deg)
STEP_S = 0.05               # the identification's communication step (docs/validation.md: its effect)


@dataclass(frozen=True)
class Parameter:
    name: str               # printed name (SNAME)
    fmi: str                # the vehicle's FMI parameter
    unit: str
    lower: float = -np.inf  # bound of the fitted value
    upper: float = np.inf


PARAMETERS = (
    Parameter("K_p", "D_l[4,4]", "N.m.s/rad", 0.0),
    Parameter("K_|p|p", "D_q[4,4,4]", "N.m.s2/rad2", 0.0),
    Parameter("M_q", "D_l[5,5]", "N.m.s/rad", 0.0),
    Parameter("M_|q|q", "D_q[5,5,5]", "N.m.s2/rad2", 0.0),
    Parameter("K_pdot", "M_a[4,4]", "kg.m2", 0.0),
    Parameter("M_qdot", "M_a[5,5]", "kg.m2", 0.0),
    Parameter("Z_|w|w", "D_q[3,3,3]", "N.s2/m2", 0.0),
    Parameter("V", "V", "m3", 0.0),
)
_V = next(p for p in PARAMETERS if p.fmi == "V")


def _scales(x0):
    """Typical sizes of the parameters, for the trust region and the difference steps."""
    floors = {"m": 0.01, "m3": 1e-4, "kg": 1.0, "N.s/m": 1.0, "N.s2/m2": 1.0}
    return np.array([max(abs(v), floors.get(p.unit, 0.05)) for p, v in zip(PARAMETERS, x0)])


def params_of(x, statics):
    """The scenario parameters {'vehicle': {FMI name: value}, 'manipulator': {...}} of a parameter vector
    and stage 1's estimate (statics.STATIC)."""
    params = {"vehicle": {p.fmi: float(v) for p, v in zip(PARAMETERS, x)}, "manipulator": {}}
    for (unit, name), v in zip(STATIC, statics):
        params[unit][name] = float(v)
    return params


class Problem:
    """The development trials' residuals as a function of the parameter vector, replayed on a Pool."""

    def __init__(self, pool, data_dir, ids, folder, step, statics):
        self.pool, self.data_dir, self.ids, self.folder, self.step = pool, data_dir, ids, folder, step
        self.statics = statics          # stage 1's estimate, held
        self.evaluations = 0
        self._cache = {}
        self._last_jacobian = None
        self.weights = None

    def blocks(self, xs):
        """For each parameter vector of xs, the per-trial residual blocks [r_trial]; replayed together."""
        jobs = [(i, params_of(x, self.statics)) for x in xs for i in self.ids]
        results = self.pool.residuals(self.data_dir, jobs, self.folder, self.step)
        self.evaluations += len(xs)
        n = len(self.ids)
        if self.weights is None:          # fixed at the first replay: every trial counts once
            sizes = np.array([len(r) for r in results[:n]], dtype=float)
            self.weights = np.sqrt(sizes.mean() / sizes)
        results = [r * self.weights[k % n] for k, r in enumerate(results)]
        return [results[k * n:(k + 1) * n] for k in range(len(xs))]

    def residuals(self, x):
        key = tuple(np.round(x, 14))
        if key not in self._cache:
            self._cache = {key: self.blocks([x])[0]}
        return np.concatenate(self._cache[key])

    def jacobian(self, x, scales):
        """Forward differences, all columns replayed at once; also returns the base blocks. The last one
        is kept: least_squares' final Jacobian is the one the intervals need."""
        key = tuple(np.round(x, 14))
        if self._last_jacobian is not None and self._last_jacobian[0] == key:
            return self._last_jacobian[1:]
        steps = 1e-3 * scales
        xs = [x] + [x + np.eye(len(x))[i] * steps[i] for i in range(len(x))]
        blocks = self.blocks(xs)
        base = np.concatenate(blocks[0])
        self._cache = {tuple(np.round(x, 14)): blocks[0]}
        J = np.column_stack([(np.concatenate(b) - base) / s for b, s in zip(blocks[1:], steps)])
        self._last_jacobian = (key, J, blocks[0])
        return J, blocks[0]


def _rows_of(blocks):
    """The trial index of every residual row."""
    return np.concatenate([np.full(len(b), g) for g, b in enumerate(blocks)])


def covariance(J, r, groups):
    """(cluster-robust sandwich, ordinary s^2 (J^T J)^-1) covariances (module docstring)."""
    bread = np.linalg.pinv(J.T @ J)
    G = groups.max() + 1
    meat = np.zeros_like(bread)
    for g in range(G):
        score = J[groups == g].T @ r[groups == g]
        meat += np.outer(score, score)
    dof = max(len(r) - J.shape[1], 1)
    return G / max(G - 1, 1) * bread @ meat @ bread, float(r @ r) / dof * bread


def leave_one_out(J, r, groups, families):
    """{family: theta_-F - theta} by one Gauss-Newton step without the family's rows."""
    steps = {}
    for family in sorted(set(families)):
        keep = ~np.isin(groups, [g for g, f in enumerate(families) if f == family])
        Jk, rk = J[keep], r[keep]
        steps[family] = -np.linalg.lstsq(Jk, rk, rcond=None)[0]
    return steps


def _data():
    """(vehicle, arm) parameters {FMI name: value} of the Hinsdale data files (the arm in the vehicle's water)."""
    from fmus.manipulator.data import load_parameters

    from .trial_scenario import ARM_DATA, vehicle_data

    vehicle = dict(vehicle_data())
    return vehicle, dict(load_parameters(ARM_DATA), rho=vehicle["rho"], g=vehicle["g"])


def _plain(x):
    return [float(v) for v in x]


def _windows(data_dir, ids):
    """{trial ID: [StillWindow]} of the trials."""
    from .evaluate import measured_attitude
    from .run import trial
    from .statics import still_windows

    out = {}
    for i in ids:
        t = trial(data_dir, i)
        out[i] = still_windows(t, measured_attitude(t))
    return out


def _statics(windows, vehicle, arm, V):
    """Stage 1 on the windows of the given trials: (estimate, ci95, rms before, rms after; deg)."""
    from .statics import fit_statics

    flat = [w for ws in windows for w in ws]
    x, ci, before, after = fit_statics(flat, dict(vehicle, V=V), arm)
    return x, ci, float(np.sqrt(np.mean(before ** 2))), float(np.sqrt(np.mean(after ** 2)))


def identify(data_dir, ids, out, step=None, workers=None, folds=True, echo=print, max_iterations=10):
    """Fit statics.STATIC (stage 1) and PARAMETERS (stage 2) on the trials `ids`; write the
    parameter file `out`; return the result dict."""
    from .run import Pool
    from .trials import family

    started = time.perf_counter()
    step = step or STEP_S
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    folder = out.parent / "identify-work"
    vehicle, arm = _data()
    x0 = np.array([float(vehicle[p.fmi]) for p in PARAMETERS])
    windows = _windows(data_dir, ids)
    statics0 = np.array([(vehicle if unit == "vehicle" else arm)[n] for unit, n in STATIC])
    statics, _, static_start, static_fit = _statics(windows.values(), vehicle, arm, vehicle["V"])
    echo(f"identify: stage 1, {sum(map(len, windows.values()))} still windows of {len(ids)} trials: trim RMS "
         f"{static_start:.3f} deg with the data files, {static_fit:.3f} deg with "
         + ", ".join(f"{n} {c:.5g}" for (_, n), c in zip(STATIC, statics)))
    scales = _scales(x0)
    lower = np.array([p.lower for p in PARAMETERS])
    upper = np.array([p.upper for p in PARAMETERS])
    x0 = np.clip(x0, lower, upper)
    with Pool(workers) as pool:
        problem = Problem(pool, data_dir, ids, folder, step, statics)
        r0 = problem.residuals(x0)
        echo(f"identify: stage 2, {len(ids)} trials, {len(r0)} residuals, start cost {0.5 * r0 @ r0:.1f} "
             f"({time.perf_counter() - started:.1f} s)")

        def jac(x):
            J, blocks = problem.jacobian(x, scales)
            r = np.concatenate(blocks)
            echo(f"  Jacobian at cost {0.5 * r @ r:.1f} ({problem.evaluations} replays of the set, "
                 f"{time.perf_counter() - started:.0f} s)")
            return J

        fit = least_squares(problem.residuals, x0, jac=jac, bounds=(lower, upper), x_scale=scales,
                            method="trf", max_nfev=max_iterations, xtol=1e-3, ftol=1e-3)
        J, blocks = problem.jacobian(fit.x, scales)
        r = np.concatenate(blocks)
        groups = _rows_of(blocks)
        robust, ordinary = covariance(J, r, groups)
        statics, statics_ci, static_before, static_after = _statics(windows.values(), vehicle, arm,
                                                                  fit.x[PARAMETERS.index(_V)])
        families = [family(i) for i in ids]
        result = {"parameters": [n for _, n in STATIC] + [p.name for p in PARAMETERS],
                  "fmi": [n for _, n in STATIC] + [p.fmi for p in PARAMETERS],
                  "unit_of": [u for u, _ in STATIC] + ["vehicle"] * len(PARAMETERS),
                  "units": ["m"] * 3 + ["rad"] + [p.unit for p in PARAMETERS],
                  "start": _plain(statics0) + _plain(x0), "estimate": _plain(statics) + _plain(fit.x),
                  "ci95_robust": _plain(statics_ci) + _plain(1.96 * np.sqrt(np.maximum(np.diag(robust), 0.0))),
                  "ci95_ordinary": [None] * len(STATIC) + _plain(1.96 * np.sqrt(np.maximum(np.diag(ordinary), 0.0))),
                  "static_trim_rms_deg": {"start": static_start, "fitted": static_after},
                  "cost_start": float(0.5 * r0 @ r0), "cost": float(0.5 * r @ r), "residuals": int(len(r)),
                  "trials": list(ids), "step_s": step, "replays_of_the_set": problem.evaluations,
                  "status": fit.message}
        if folds:
            result["folds"] = _folds(pool, data_dir, ids, folder, step, fit.x, J, r, groups, families,
                                     windows, vehicle, arm)
    result["wall_s"] = round(time.perf_counter() - started, 1)
    result["summary"] = _summary(result)
    _write(out, result)
    for line in _table(result):
        echo(line)
    echo(f"parameters: {out} ({result['wall_s']} s)")
    return result


def _folds(pool, data_dir, ids, folder, step, x, J, r, groups, families, windows, vehicle, arm):
    """Leave-one-family-out: each family replayed with the fit that left it out (module docstring)."""
    from .evaluate import attitude_rmse

    steps = leave_one_out(J, r, groups, families)
    names = sorted(steps)
    fold_x, fold_statics, jobs = {}, {}, []
    for f in names:
        fold_x[f] = np.clip(x + steps[f], [p.lower for p in PARAMETERS], [p.upper for p in PARAMETERS])
        others = [windows[i] for i, fi in zip(ids, families) if fi != f]
        fold_statics[f] = _statics(others, vehicle, arm, fold_x[f][PARAMETERS.index(_V)])[0]
        jobs += [(i, params_of(fold_x[f], fold_statics[f])) for i, fi in zip(ids, families) if fi == f]
    records = pool.records(data_dir, jobs, folder, step)
    out, k = {}, 0
    for f in names:
        members = [i for i, fi in zip(ids, families) if fi == f]
        scored = [attitude_rmse(rec) for rec in records[k:k + len(members)]]
        k += len(members)
        out[f] = {"trials": members, "estimate": _plain(fold_statics[f]) + _plain(fold_x[f]),
                  "pitch_rmse": round(float(np.mean([s[0] for s in scored])), 4),
                  "roll_rmse": round(float(np.mean([s[1] for s in scored])), 4)}
    return out


def _summary(result):
    x = np.array(result["estimate"])
    summary = {p: {"estimate": round(v, 6), "ci95": round(c, 6)}
               for p, v, c in zip(result["parameters"], x, result["ci95_robust"])}
    if "folds" in result:
        estimates = np.array([f["estimate"] for f in result["folds"].values()])
        spread = np.max(np.abs(estimates - x), axis=0)
        for p, s in zip(result["parameters"], spread):
            summary[p]["fold_max_change"] = round(float(s), 6)
        summary["folds_pitch_rmse"] = round(float(np.mean([f["pitch_rmse"] for f in result["folds"].values()])), 4)
        summary["folds_roll_rmse"] = round(float(np.mean([f["roll_rmse"] for f in result["folds"].values()])), 4)
    return summary


def _table(result):
    lines = ["  parameter   start        estimate     95 % CI (trials)   95 % CI (ordinary)  fold max change"]
    none = float("nan")
    folds = result.get("folds")
    spread = (np.max(np.abs(np.array([f["estimate"] for f in folds.values()]) - np.array(result["estimate"])),
                     axis=0) if folds else [np.nan] * len(result["estimate"]))
    for name, unit, x0, x, ci, co, s in zip(result["parameters"], result["units"], result["start"],
                                            result["estimate"], result["ci95_robust"], result["ci95_ordinary"],
                                            spread):
        lines.append(f"  {name:10s} {x0:12.5g} {x:12.5g}  +- {ci:<14.3g}  +- {none if co is None else co:<14.3g}  "
                     f"{s:.3g} {unit}")
    if folds:
        lines.append(f"  leave-one-family-out ({len(folds)} folds): pitch RMSE {result['summary']['folds_pitch_rmse']}"
                     f" deg, roll RMSE {result['summary']['folds_roll_rmse']} deg on the left-out trials")
    return lines


def _write(out, result):
    """The parameter file: `vehicle:` {FMI name: estimate} (what validate --params reads), one a line with
    its name, unit and interval, and, under `identified:`, the whole result (start, estimates, intervals,
    folds, costs)."""
    from ruamel.yaml import YAML

    lines = ["# Parameters identified from the Hinsdale 2023 development trials (python -m cosim identify;",
             "# docs/validation.md), laid over the data files (fmus/vehicle/hinsdale_bluerov2.yaml,",
             "# fmus/manipulator/hinsdale_alpha.yaml) by `validate --params`."]
    rows = list(zip(result["unit_of"], result["parameters"], result["fmi"], result["units"], result["estimate"],
                    result["ci95_robust"]))
    for section in ("vehicle", "manipulator"):
        lines.append(f"{section}:")
        lines += [f"  '{fmi}': {x!r}    # {name}, {unit}, 95 % interval +- {ci:.3g} (clustered by trial)"
                  for unit_of, name, fmi, unit, x, ci in rows if unit_of == section]
    yaml = YAML()
    yaml.default_flow_style = False
    with out.open("w") as f:
        f.write("\n".join(lines) + "\n")
        yaml.dump({"identified": {k: v for k, v in result.items() if k != "summary"}}, f)
