"""The validation report: `report.json` (every trial's record and the means) and `report.md` (the table,
ours beside the authors' simulator where it exists, the targets of issue 28)."""
import json
from pathlib import Path

import numpy as np

ATTITUDE = ("pitch_rmse", "pitch_max", "roll_rmse", "roll_max", "shift_s", "pitch_rmse_shifted",
            "roll_rmse_shifted")
TARGETS = {"pitch_rmse": 1.0, "roll_rmse": 1.0, "pitch_max": 4.0, "worst_rmse": 2.5, "trim_deg": 0.3,
           "heave_rmse": 0.08}                          # issue 28, development set


def _mean(values):
    values = [v for v in values if v is not None and np.isfinite(v)]
    return round(float(np.mean(values)), 4) if values else None


def summary(records):
    """Means over the scored trials: ours (all, and the `_alt_` ones), the authors' (the `_alt_` ones)."""
    ok = [r for r in records if r.get("status") == "ok"]
    alt = [r for r in ok if "theirs" in r]
    out = {"trials": len(records), "scored": len(ok), "failed": [r["id"] for r in records if r not in ok]}
    out["ours"] = {k: _mean(r["ours"][k] for r in ok) for k in ATTITUDE + ("heave_rmse",)}
    out["ours"]["worst_rmse"] = max((max(r["ours"]["pitch_rmse"], r["ours"]["roll_rmse"]) for r in ok), default=None)
    trimmed = [r["trim"] for r in ok if "trim" in r]
    trims = [max(abs(t["roll_deg"]), abs(t["pitch_deg"])) for t in trimmed]
    out["ours"]["trim_deg_mean"] = _mean(trims)           # mean over trials of the larger |error|
    out["ours"]["trim_deg_max"] = round(max(trims), 4) if trims else None
    out["ours"]["trim_bias_roll_deg"] = _mean(t["roll_deg"] for t in trimmed)     # mean signed errors
    out["ours"]["trim_bias_pitch_deg"] = _mean(t["pitch_deg"] for t in trimmed)
    out["drift_m"] = {"measured": _mean(r["measured"]["drift_m"] for r in ok), "ours": _mean(r["ours"]["drift_m"] for r in ok)}
    out["rise_m"] = {"measured": _mean(r["measured"]["rise_m"] for r in ok), "ours": _mean(r["ours"]["rise_m"] for r in ok)}
    out["ours_alt"] = {k: _mean(r["ours"][k] for r in alt) for k in ATTITUDE}
    out["theirs_alt"] = {k: _mean(r["theirs"][k] for r in alt) for k in ATTITUDE}
    out["joints_max_deg"] = max((r["joints"]["max_deg"] for r in ok), default=None)
    return out


def _fmt(value, digits=2):
    return "-" if value is None else f"{value:.{digits}f}"


def _row(r):
    o, t = r["ours"], r.get("theirs") or {}
    trim = r.get("trim")
    trim_text = f"{trim['roll_deg']:+.2f} / {trim['pitch_deg']:+.2f}" if trim else "-"
    return (f"| {r['id']} | {_fmt(o['pitch_rmse'])} | {_fmt(t.get('pitch_rmse'))} | {_fmt(o['pitch_max'])} | "
            f"{_fmt(t.get('pitch_max'))} | {_fmt(o['roll_rmse'])} | {_fmt(t.get('roll_rmse'))} | "
            f"{o['shift_s']:+.2f} | {_fmt(o['heave_rmse'], 3)} | {r['measured']['rise_m']:.2f} / "
            f"{o['rise_m']:.2f} | {trim_text} | {_fmt(r['joints']['max_deg'], 3)} | {'; '.join(r['flags'])} |")


def write_report(records, folder, context):
    """Write report.json and report.md into `folder`; return the summary. `context`: what was run
    (data set, trials, parameters, step), printed at the head of both."""
    folder = Path(folder)
    result = summary(records)
    (folder / "report.json").write_text(json.dumps({"context": context, "summary": result, "trials": records},
                                                   indent=1))
    o, oa, ta = result["ours"], result["ours_alt"], result["theirs_alt"]
    lines = [f"# Hinsdale 2023 pool trials replayed ({context.get('set', 'trials')})", "",
             f"Data: {context.get('data')}; parameters: {context.get('params') or 'the data files only'}; "
             f"step {context.get('step')} s; {result['scored']} of {result['trials']} trials scored"
             + (f", failed: {', '.join(result['failed'])}" if result["failed"] else "") + ".", "",
             "Angles in degrees (NED/FRD: pitch positive nose up), errors model - measured; shift s: the model "
             "matches measured(t - s) best; heave RMSE of the displacement from the start (m); rise measured / "
             "ours (m); trim error: the model's static equilibrium in the start pose - the mean measured "
             "attitude before the arm moves (roll / pitch).", "",
             ("Duplicated trials: " + "; ".join(context["duplicates"]) + "." if context.get("duplicates")
              else "No duplicated trials (joint logs correlating above 0.999 after a shift)."), "",
             "## Means", "",
             "| | pitch RMSE | pitch max | roll RMSE | roll max | pitch RMSE shifted | heave RMSE (m) | trim error mean / max |",
             "|---|---|---|---|---|---|---|---|",
             f"| ours, all scored trials | {_fmt(o['pitch_rmse'])} | {_fmt(o['pitch_max'])} | {_fmt(o['roll_rmse'])} | "
             f"{_fmt(o['roll_max'])} | {_fmt(o['pitch_rmse_shifted'])} | {_fmt(o['heave_rmse'], 3)} | "
             f"{_fmt(o['trim_deg_mean'])} / {_fmt(o['trim_deg_max'])} |",
             f"| ours, `_alt_` trials | {_fmt(oa['pitch_rmse'])} | {_fmt(oa['pitch_max'])} | {_fmt(oa['roll_rmse'])} | "
             f"{_fmt(oa['roll_max'])} | {_fmt(oa['pitch_rmse_shifted'])} | | |",
             f"| authors' simulator, `_alt_` trials | {_fmt(ta['pitch_rmse'])} | {_fmt(ta['pitch_max'])} | "
             f"{_fmt(ta['roll_rmse'])} | {_fmt(ta['roll_max'])} | {_fmt(ta['pitch_rmse_shifted'])} | | |", "",
             f"Trim error over {len([r for r in records if 'trim' in r])} trials with a still window before the arm "
             f"moves: mean signed (bias) roll {_fmt(o['trim_bias_roll_deg'])}, pitch {_fmt(o['trim_bias_pitch_deg'])} "
             "deg.", "",
             f"Mean rise measured / ours: {_fmt(result['rise_m']['measured'])} / {_fmt(result['rise_m']['ours'])} m; "
             f"mean horizontal drift measured / ours: {_fmt(result['drift_m']['measured'])} / "
             f"{_fmt(result['drift_m']['ours'])} m (no modelled cause: a tether, the pool's water; not fitted).", "",
             f"Worst trial RMSE (pitch or roll): {_fmt(o['worst_rmse'])} deg; largest joint replay error "
             f"{_fmt(result['joints_max_deg'], 3)} deg.", "",
             "## Trials", "",
             "| trial | pitch RMSE ours | theirs | pitch max ours | theirs | roll RMSE ours | theirs | shift (s) | "
             "heave RMSE | rise meas / ours | trim error | joints max | flags |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    lines += [_row(r) for r in records if r.get("status") == "ok"]
    lines += [f"| {r['id']} | failed: {' '.join(r['error'].split())} |" for r in records if r.get("status") != "ok"]
    (folder / "report.md").write_text("\n".join(lines) + "\n")
    return result
