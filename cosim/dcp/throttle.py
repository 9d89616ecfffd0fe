"""A log that a flood cannot fill: each kind of message from each sender is written at most once per
interval, with the count of those held back since, and the table of (kind, sender) stays bounded."""
import time as wallclock


class ThrottledLog:
    """`log(kind, sender, text)` writes through `write` at most once per `interval` s per (kind, sender)."""

    def __init__(self, write, interval=10.0, max_keys=1024):
        self.write, self.interval, self.max_keys = write, interval, max_keys
        self._last = {}                 # (kind, sender) -> [time written, held back since]

    def __call__(self, kind, sender, text):
        now = wallclock.monotonic()
        key = (kind, sender)
        entry = self._last.get(key)
        if entry is not None and now - entry[0] < self.interval:
            entry[1] += 1
            return
        if entry is None and len(self._last) >= self.max_keys:
            self._last.clear()          # many senders: forget the oldest window rather than grow
        held = entry[1] if entry is not None else 0
        self._last[key] = [now, 0]
        self.write(text + (f" ({held} more like it held back)" if held else ""))
