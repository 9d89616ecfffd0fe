"""The validation commands, registered on `python -m cosim` (pyproject's `uvms_cosim.commands` entry
points): `validate hinsdale DATA_DIR` and `identify DATA_DIR`. Imports stay inside the commands so
that the master's command line starts without them."""
import json
import time
from pathlib import Path

import click

from cosim.errors import CosimError

DEFAULT_OUT = Path("results") / "validation"


def _workers(value):
    import os
    return value or os.cpu_count() or 1


def read_params(path):
    """{'vehicle': {FMI name: value}, 'manipulator': {...}} of a parameter file (identify writes them)."""
    from ruamel.yaml import YAML

    path = Path(path)
    try:
        data = YAML(typ="safe").load(path.read_text())
    except OSError as exc:
        raise CosimError(f"cannot read the parameter file: {exc.strerror}", where=str(path)) from None
    except Exception as exc:
        raise CosimError(f"not YAML: {exc}", where=str(path)) from None
    if not isinstance(data, dict) or not set(data) <= {"vehicle", "manipulator", "identified"}:
        raise CosimError("a parameter file maps `vehicle:` and `manipulator:` to {FMI parameter: value}",
                         where=str(path))
    params = {}
    for unit in ("vehicle", "manipulator"):
        values = data.get(unit) or {}
        bad = [k for k, v in values.items() if not isinstance(v, (int, float)) or isinstance(v, bool)]
        if bad:
            raise CosimError(f"{unit}.{bad[0]}: {values[bad[0]]!r} is not a number", where=str(path))
        params[unit] = {k: float(v) for k, v in values.items()}
    return params


def duplicates(data_dir, ids):
    """The data set's duplicated trials (checks.detect_duplicates on every trial's joint log) that involve
    one of `ids`: [(id_a, id_b, shift, r)]."""
    import types

    from .checks import detect_duplicates
    from .logs import read_joints
    from .trials import _folders, log_path, trial_ids

    logs, _ = _folders(data_dir)
    trials = [types.SimpleNamespace(id=i, joints=read_joints(log_path(logs, i, "joint_states")))
              for i in trial_ids(data_dir)]
    return [d for d in detect_duplicates(trials) if d[0] in ids or d[1] in ids]


@click.group()
def validate():
    """Replay measured trials through the project's units and score the model against them."""


@validate.command("hinsdale")
@click.argument("data_dir", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--trials", help="Comma-separated trial IDs (default: the set).")
@click.option("--set", "which", type=click.Choice(["dev", "held-out", "all"]), default="dev", show_default=True,
              help="The trial set when --trials is not given.")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=DEFAULT_OUT, show_default=True,
              help="Folder of the CSVs, figures and report.")
@click.option("--params", type=click.Path(exists=True, dir_okay=False, path_type=Path),
              help="Parameter file laid over the data files (identify writes one).")
@click.option("--step", type=float, help="Communication step, s (default 0.02).")
@click.option("--workers", type=int, help="Worker processes (default: one per core).")
@click.option("--no-figures", is_flag=True, help="Skip the per-trial figures.")
def hinsdale(data_dir, trials, which, out, params, step, workers, no_figures):
    """Replay the Hinsdale 2023 pool trials (hkolano/UVMS-SysID-with-EAs, data/) of DATA_DIR: writes
    OUT/<ID>.csv, OUT/<ID>.png, OUT/report.md and OUT/report.json."""
    from tqdm import tqdm

    from .report import write_report
    from .run import Pool
    from .sets import resolve

    ids = resolve(data_dir, trials, which)
    values = read_params(params) if params else None
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    with Pool(_workers(workers)) as pool, tqdm(total=len(ids), desc="trials", unit="trial") as bar:
        records = pool.map(data_dir.resolve(), ids, out.resolve(), values, step, figure=not no_figures,
                           progress=bar)
    from .checks import duplicate_flags

    pairs = duplicates(data_dir, ids)
    for record in records:
        record.setdefault("flags", []).extend(line for line, (a, b, *_) in zip(duplicate_flags(pairs), pairs)
                                              if record["id"] in (a, b))
    context = {"data": str(data_dir), "set": trials or which, "params": str(params) if params else None,
               "step": step or 0.02, "wall_s": round(time.perf_counter() - started, 1),
               "duplicates": duplicate_flags(pairs)}
    result = write_report(records, out, context)
    o, t = result["ours"], result["theirs_alt"]
    click.echo(f"{result['scored']} of {len(ids)} trials in {context['wall_s']} s: pitch RMSE {o['pitch_rmse']} "
               f"deg (max {o['pitch_max']}), roll RMSE {o['roll_rmse']} deg, heave RMSE {o['heave_rmse']} m, "
               f"trim error mean {o['trim_deg_mean']} deg"
               + (f"; authors' simulator on the _alt_ trials: pitch {t['pitch_rmse']}, roll {t['roll_rmse']} deg"
                  if t["pitch_rmse"] is not None else ""))
    for line in context["duplicates"]:
        click.echo(f"  duplicate: {line}")
    click.echo(f"  report: {out / 'report.md'}")
    interrupted = [r["id"] for r in records if r.get("status") == "interrupted"]
    if interrupted:
        from cosim.errors import Interrupted

        raise Interrupted(f"after {len(records) - len(interrupted)} of {len(ids)} trials: their report is in "
                          f"{out / 'report.md'}")
    if result["failed"]:
        first = next(r for r in records if r.get("status") != "ok")
        raise CosimError(f"{len(result['failed'])} trial(s) failed: {', '.join(result['failed'])}; {first['id']}: "
                         f"{first['error']}", hint=f"every trial's error is in {out / 'report.md'}"
                         + (f"; the parameters came from {params}" if params else ""))


@click.command()
@click.argument("data_dir", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--trials", help="Comma-separated development trial IDs (default: the development set).")
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path),
              default=DEFAULT_OUT / "identified.yaml", show_default=True, help="The parameter file written.")
@click.option("--step", type=float, help="Communication step, s (default 0.02).")
@click.option("--workers", type=int, help="Worker processes (default: one per core).")
@click.option("--no-folds", is_flag=True, help="Skip the leave-one-family-out check.")
def identify(data_dir, trials, out, step, workers, no_folds):
    """Fit the vehicle's uncertain parameters to the development set of DATA_DIR (Hinsdale 2023) by
    least squares; print estimates with confidence intervals, check them leave-one-family-out, write OUT."""
    from .identification import identify as run

    from .sets import require_dev, resolve

    ids = resolve(data_dir, trials, "dev")
    require_dev(ids)
    result = run(data_dir.resolve(), ids, out, step=step, workers=_workers(workers), folds=not no_folds,
                 echo=click.echo)
    click.echo(json.dumps(result["summary"], indent=1))
