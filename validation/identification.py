"""Identification of the vehicle's uncertain parameters from the development trials (issue 28 item 6).

The model is the validation's own: every residual comes from replaying a trial through the master
(run.py), so what is fitted is what `validate` scores. Residuals, per trial, sampled at RATE_HZ over
the scored span:
    r = [theta - theta_m (deg); phi - phi_m (deg); ((z - z0) - (z_m - z_m0)) / HEAVE_SCALE]
(HEAVE_SCALE m of heave weigh as much as 1 deg). scipy's least_squares (trust region reflective, the
bounds below) with a forward-difference Jacobian whose columns are replayed in parallel.

Confidence intervals: the residuals of one trial are correlated in time, so the covariance is the
cluster-robust sandwich over trials (Liang & Zeger 1986),
    C = G/(G-1) (J^T J)^-1 [sum_g J_g^T r_g r_g^T J_g] (J^T J)^-1,
G the number of trials, 95 % intervals +-1.96 sqrt(C_ii); the ordinary s^2 (J^T J)^-1 is printed beside.
Leave-one-family-out: for each trajectory family F the fit without it, by one Gauss-Newton step from the
full estimate (theta_-F = theta - (J_-F^T J_-F)^-1 J_-F^T r_-F, a linearisation), then F's trials replayed
with theta_-F and scored: the error on trials the fit never saw, and how far the estimates move.
"""
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

RATE_HZ = 5.0
HEAVE_SCALE = 0.05          # m per deg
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
    Parameter("K_|p|p", "D_q[4,4]", "N.m.s2/rad2", 0.0),
    Parameter("M_q", "D_l[5,5]", "N.m.s/rad", 0.0),
    Parameter("M_|q|q", "D_q[5,5]", "N.m.s2/rad2", 0.0),
    Parameter("K_pdot", "M_a[4,4]", "kg.m2", 0.0),
    Parameter("M_qdot", "M_a[5,5]", "kg.m2", 0.0),
    Parameter("x_B", "x_B", "m", -0.2, 0.2),
    Parameter("y_B", "y_B", "m", -0.2, 0.2),
    Parameter("z_B", "z_B", "m", -0.2, 0.2),
    Parameter("V", "V", "m3", 0.0),
)


def _scales(x0):
    """Typical sizes of the parameters, for the trust region and the difference steps."""
    floors = {"m": 0.01, "m3": 1e-4}
    return np.array([max(abs(v), floors.get(p.unit, 0.05)) for p, v in zip(PARAMETERS, x0)])


def params_of(x):
    """The scenario parameters {'vehicle': {FMI name: value}} of a parameter vector."""
    return {"vehicle": {p.fmi: float(v) for p, v in zip(PARAMETERS, x)}}


class Problem:
    """The development trials' residuals as a function of the parameter vector, replayed on a Pool."""

    def __init__(self, pool, data_dir, ids, folder, step, echo):
        self.pool, self.data_dir, self.ids, self.folder, self.step, self.echo = pool, data_dir, ids, folder, step, echo
        self.evaluations = 0
        self._cache = {}

    def blocks(self, xs):
        """For each parameter vector of xs, the per-trial residual blocks [r_trial]; replayed together."""
        jobs = [(i, params_of(x)) for x in xs for i in self.ids]
        results = self.pool.residuals(self.data_dir, jobs, self.folder, self.step)
        self.evaluations += len(xs)
        n = len(self.ids)
        return [results[k * n:(k + 1) * n] for k in range(len(xs))]

    def residuals(self, x):
        key = tuple(np.round(x, 14))
        if key not in self._cache:
            self._cache = {key: self.blocks([x])[0]}
        return np.concatenate(self._cache[key])

    def jacobian(self, x, scales):
        """Forward differences, all columns replayed at once; also returns the base blocks."""
        steps = 1e-3 * scales
        xs = [x] + [x + np.eye(len(x))[i] * steps[i] for i in range(len(x))]
        blocks = self.blocks(xs)
        base = np.concatenate(blocks[0])
        self._cache = {tuple(np.round(x, 14)): blocks[0]}
        J = np.column_stack([(np.concatenate(b) - base) / s for b, s in zip(blocks[1:], steps)])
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


def _start(data_dir):
    """The starting vector: the Hinsdale vehicle file's values."""
    from fmus.vehicle.parts import load_parameters

    from .trial_scenario import VEHICLE_DATA

    values = load_parameters(VEHICLE_DATA)
    return np.array([float(values[p.fmi]) for p in PARAMETERS])


def _plain(x):
    return [float(v) for v in x]


def identify(data_dir, ids, out, step=None, workers=None, folds=True, echo=print, max_iterations=8):
    """Fit PARAMETERS on the trials `ids`; write the parameter file `out`; return the result dict."""
    from .run import Pool
    from .trials import family

    started = time.perf_counter()
    step = step or STEP_S
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    folder = out.parent / "identify-work"
    x0 = _start(data_dir)
    scales = _scales(x0)
    lower = np.array([p.lower for p in PARAMETERS])
    upper = np.array([p.upper for p in PARAMETERS])
    x0 = np.clip(x0, lower, upper)
    with Pool(workers) as pool:
        problem = Problem(pool, data_dir, ids, folder, step, echo)
        r0 = problem.residuals(x0)
        echo(f"identify: {len(ids)} trials, {len(r0)} residuals, start cost {0.5 * r0 @ r0:.1f} "
             f"({time.perf_counter() - started:.1f} s)")

        def jac(x):
            J, _ = problem.jacobian(x, scales)
            echo(f"  Jacobian at cost {0.5 * problem.residuals(x) @ problem.residuals(x):.1f} "
                 f"({problem.evaluations} replays of the set, {time.perf_counter() - started:.0f} s)")
            return J

        fit = least_squares(problem.residuals, x0, jac=jac, bounds=(lower, upper), x_scale=scales,
                            method="trf", max_nfev=max_iterations, xtol=1e-4, ftol=1e-4)
        J, blocks = problem.jacobian(fit.x, scales)
        r = np.concatenate(blocks)
        groups = _rows_of(blocks)
        robust, ordinary = covariance(J, r, groups)
        families = [family(i) for i in ids]
        result = {"parameters": [p.name for p in PARAMETERS], "fmi": [p.fmi for p in PARAMETERS],
                  "units": [p.unit for p in PARAMETERS], "start": _plain(x0), "estimate": _plain(fit.x),
                  "ci95_robust": _plain(1.96 * np.sqrt(np.maximum(np.diag(robust), 0.0))),
                  "ci95_ordinary": _plain(1.96 * np.sqrt(np.maximum(np.diag(ordinary), 0.0))),
                  "cost_start": float(0.5 * r0 @ r0), "cost": float(0.5 * r @ r), "residuals": int(len(r)),
                  "trials": list(ids), "step_s": step, "replays_of_the_set": problem.evaluations,
                  "status": fit.message}
        if folds:
            result["folds"] = _folds(pool, data_dir, ids, folder, step, fit.x, J, r, groups, families)
    result["wall_s"] = round(time.perf_counter() - started, 1)
    result["summary"] = _summary(result)
    _write(out, result)
    for line in _table(result):
        echo(line)
    echo(f"parameters: {out} ({result['wall_s']} s)")
    return result


def _folds(pool, data_dir, ids, folder, step, x, J, r, groups, families):
    """Leave-one-family-out: each family replayed with the fit that left it out (module docstring)."""
    from .evaluate import attitude_rmse

    steps = leave_one_out(J, r, groups, families)
    out = {}
    names = sorted(steps)
    records = pool.records(data_dir, [(i, params_of(x + steps[f])) for f in names
                                      for i, fi in zip(ids, families) if fi == f], folder, step)
    k = 0
    for f in names:
        members = [i for i, fi in zip(ids, families) if fi == f]
        scored = [attitude_rmse(rec) for rec in records[k:k + len(members)]]
        k += len(members)
        out[f] = {"trials": members, "estimate": _plain(x + steps[f]),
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
    folds = result.get("folds")
    spread = (np.max(np.abs(np.array([f["estimate"] for f in folds.values()]) - np.array(result["estimate"])),
                     axis=0) if folds else [np.nan] * len(result["estimate"]))
    for name, unit, x0, x, ci, co, s in zip(result["parameters"], result["units"], result["start"],
                                            result["estimate"], result["ci95_robust"], result["ci95_ordinary"],
                                            spread):
        lines.append(f"  {name:10s} {x0:12.5g} {x:12.5g}  +- {ci:<14.3g}  +- {co:<14.3g}  {s:.3g} {unit}")
    if folds:
        lines.append(f"  leave-one-family-out ({len(folds)} folds): pitch RMSE {result['summary']['folds_pitch_rmse']}"
                     f" deg, roll RMSE {result['summary']['folds_roll_rmse']} deg on the left-out trials")
    return lines


def _write(out, result):
    """The parameter file: `vehicle:` {FMI name: estimate} (what validate --params reads) and, under
    `identified:`, the estimates with their intervals and folds."""
    from ruamel.yaml import YAML

    yaml = YAML()
    yaml.default_flow_style = None
    data = {"vehicle": dict(zip(result["fmi"], result["estimate"])),
            "identified": {k: v for k, v in result.items() if k != "summary"}}
    with out.open("w") as f:
        f.write("# Vehicle parameters identified from the Hinsdale 2023 development trials "
                "(python -m cosim identify; docs/validation.md)\n")
        yaml.dump(data, f)
