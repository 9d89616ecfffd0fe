"""The statistics of a paced run (cosim/pacing.py) in its summary and sidecar, and their words."""
import numpy as np

from .observer import Observer


class RealTimeStats(Observer):
    """The pacing's statistics in `result.summary["real_time"]` (and the sidecar), over the paced steps
    (all but the start-up step): median, p99 and max of the lateness and compute time (ms), the
    overruns and the achieved real-time factor (their simulated time over the wall time from the first
    one's deadline to the run's end, or to the last one's end of slot if the run stopped before); and
    the start-up step's time."""

    def simulation_ended(self, execution, result):
        pacer = execution.pacer
        if pacer is None or pacer.done < 2:
            return
        paced = pacer.done - 1
        result.summary["real_time"] = {
            "overrun_policy": pacer.config.overrun,
            "step_ms": 1e3 * pacer.step,
            "steps": paced,
            "lateness_ms": _spread(pacer.lateness[1:pacer.done]),
            "compute_ms": _spread(pacer.compute[1:pacer.done]),
            "overruns": pacer.overruns,
            "resyncs": pacer.resyncs,
            "resync_dropped_ms": round(1e3 * pacer.dropped, 3),
            "real_time_factor": round(paced * pacer.step / (max(pacer.last, pacer.deadline(pacer.done))
                                                             - (pacer.origin + pacer.step)), 4),
            "start_up_ms": round(1e3 * float(pacer.compute[0]), 3),
        }


def _spread(seconds):
    """Median, p99 and max of `seconds`, in ms."""
    median, p99 = np.percentile(seconds, [50, 99])
    return {"median": round(1e3 * float(median), 4), "p99": round(1e3 * float(p99), 4),
            "max": round(1e3 * float(seconds.max()), 4)}


def _count(n, noun):
    """'1 overrun', '0 overruns', '2 overruns'."""
    return f"{n} {noun}" + ("" if n == 1 else "s")


def describe(summary):
    """Lines for the run summary, if the run was paced."""
    stats = summary.get("real_time")
    if stats is None:
        return []
    late, busy = stats["lateness_ms"], stats["compute_ms"]
    return [f"real time ({stats['step_ms']:g} ms steps, overrun policy {stats['overrun_policy']}): lateness "
            f"median {late['median']:.3f} ms, p99 {late['p99']:.3f} ms, max {late['max']:.3f} ms; "
            f"{_count(stats['overruns'], 'overrun')} in {_count(stats['steps'], 'step')}"
            + (f", {_count(stats['resyncs'], 're-synchronisation')} after stalls ({stats['resync_dropped_ms']:.1f} "
               "ms dropped)" if stats.get("resyncs") else "")
            + f"; achieved real-time factor {stats['real_time_factor']:.4f}",
            f"  compute per step: median {busy['median']:.3f} ms, p99 {busy['p99']:.3f} ms, max {busy['max']:.3f} ms; "
            f"start-up step (untimed) {stats['start_up_ms']:.1f} ms"]
