"""The counters of the links to DCP slaves, for the summary (docs/hil.md)."""
from ..dcp.auth import describe as describe_auth
from .observer import Observer


class LinkCounters(Observer):
    """The counters of every unit that keeps them (a DCP slave's link: PDUs sent, received, lost,
    duplicated, out of order, late, silent steps...) in `summary["links"]`, at the end of the run."""

    def simulation_ended(self, execution, result):
        links = {name: unit.counters() for name, unit in execution.system.units.items()
                 if callable(getattr(unit, "counters", None))}
        if links:
            result.summary["links"] = links


def describe_links(summary):
    """Lines for the run summary: each link's counts that are not zero."""
    lines = []
    for name, counts in summary.get("links", {}).items():
        shown = ", ".join(f"{key} {value}" for key, value in counts.items() if isinstance(value, int) and value)
        trip = counts.get("round_trip_s")
        if trip:
            shown += f"; round trip median {1e3 * trip['median']:.3f} ms, p99 {1e3 * trip['p99']:.3f} ms"
        arrival, age = counts.get("arrival_interval_s"), counts.get("sample_age_steps")
        if arrival:
            shown += (f"; outputs every {1e3 * arrival['median']:.2f} ms (p99 {1e3 * arrival['p99']:.2f}, max "
                      f"{1e3 * arrival['max']:.2f}), sample age median {age['median']:.2f} steps (p99 "
                      f"{age['p99']:.2f}, max {age['max']:.2f})")
        auth = counts.get("auth")
        if auth:
            shown += f"; {describe_auth(auth)}"
        if counts.get("bursts") or counts.get("aged"):
            shown += (f"; FLAGGED: {counts.get('bursts', 0)} steps found a burst of outputs (up to "
                      f"{counts.get('max_burst', 0)} arrived within a quarter period of each other), "
                      f"{counts.get('aged', 0)} used a sample older than max_age_steps")
        lines.append(f"link {name}: {shown or 'no traffic'}")
    return lines
