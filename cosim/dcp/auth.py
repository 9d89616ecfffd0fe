"""Authentication of DCP PDUs with a shared key: our extension, appended after the standard PDU.

DCP 1.0 has no security of its own (the standard leaves it to the network). With a shared key, every
datagram is

    standard PDU | counter u64 little-endian | tag 16 bytes

where tag = HMAC-SHA256(key, direction | counter | PDU) truncated to 16 bytes (RFC 2104; truncation
as RFC 4868 allows), direction b"M>S" from master to slave and b"S>M" back, so that a PDU cannot be
reflected to its sender. Each sender numbers its datagrams one by one from its wall clock in
nanoseconds at its start, so that a restarted sender continues above every counter it used before.

The receiver keeps an anti-replay window per direction, as IPsec (RFC 4303, 3.4.3) and DTLS (RFC 6347,
4.1.2.6) do: the highest counter accepted and a bitmap of the WINDOW counters below it. A datagram is
first checked for its tag, then: above the highest, accepted (the window slides); inside the window and
not seen, accepted once (`late`: the network reordered it); seen, refused (`duplicate`); below the window,
refused (`stale`). The window is per direction, not per sender address: the address is not
authenticated, and a window per address would take a captured datagram sent again from another port as
new. A refused datagram is counted and never decoded. Without a key the PDUs are plain DCP, which is
what DCPLib speaks.
"""
import hashlib
import hmac
import struct
import time
from pathlib import Path

from ..errors import CosimError

TAG_BYTES = 16
COUNTER = struct.Struct("<Q")
OVERHEAD = COUNTER.size + TAG_BYTES
MIN_KEY_BYTES = 16
TO_SLAVE, TO_MASTER = b"M>S", b"S>M"
WINDOW = 256                # counters below the highest accepted that are still told apart
REFUSALS = ("missing", "bad", "duplicate", "stale")
COUNTS = ("accepted", "late") + REFUSALS


def describe(counts):
    """The authenticator's counts in words, as the link's line and the slave's log give them."""
    return (f"authenticated: {counts['accepted']} accepted ({counts['late']} late, reordered), refused "
            f"{counts['duplicate']} duplicates, {counts['stale']} below the window, {counts['bad']} wrong tags, "
            f"{counts['missing']} without a tag")


class AuthError(ValueError):
    """A datagram refused by the authentication: `reason` is one of REFUSALS (no tag, a wrong tag, a
    counter already accepted, a counter below the window)."""

    def __init__(self, reason, message):
        super().__init__(message)
        self.reason = reason


def load_key(key=None, key_file=None):
    """The shared key as bytes from its text or a file holding it, or None; CosimError if too short."""
    if key is not None and key_file is not None:
        raise CosimError("give the shared key either as text or as a file, not both")
    if key_file is not None:
        try:
            raw = Path(key_file).read_bytes().strip()
        except OSError as exc:
            raise CosimError(f"cannot read the key file {str(key_file)!r}: {exc.strerror}") from None
    elif key is not None:
        raw = key.encode("utf-8")
    else:
        return None
    if len(raw) < MIN_KEY_BYTES:
        raise CosimError(f"the shared key has {len(raw)} bytes; it needs at least {MIN_KEY_BYTES}",
                         hint="generate one with `python -c 'import secrets; print(secrets.token_hex(32))'`")
    return raw


class ReplayWindow:
    """The counters accepted of one direction: the highest and a bitmap of the WINDOW below it (bit i:
    highest - i was accepted)."""

    def __init__(self, size=WINDOW):
        self.size = size
        self.highest = None
        self.seen = 0

    def admit(self, counter):
        """'fresh' (above the highest), 'late' (inside the window, not seen), 'duplicate' or 'stale';
        the first two are recorded as accepted."""
        if self.highest is None or counter > self.highest:
            shift = self.size if self.highest is None else counter - self.highest
            self.seen = ((self.seen << shift) | 1) & ((1 << self.size) - 1) if shift < self.size else 1
            self.highest = counter
            return "fresh"
        behind = self.highest - counter
        if behind >= self.size:
            return "stale"
        if self.seen >> behind & 1:
            return "duplicate"
        self.seen |= 1 << behind
        return "late"


class Authenticator:
    """Seals outgoing PDUs and opens incoming ones for one side (`sends` is TO_SLAVE on the master);
    `counts` says what became of every datagram opened (COUNTS: accepted includes late)."""

    def __init__(self, key, sends):
        self._key = key
        self._sends = sends
        self._receives = TO_MASTER if sends == TO_SLAVE else TO_SLAVE
        self._counter = time.time_ns()
        self.window = ReplayWindow()
        self.counts = dict.fromkeys(COUNTS, 0)

    def _tag(self, direction, counter_bytes, pdu):
        return hmac.new(self._key, direction + counter_bytes + pdu, hashlib.sha256).digest()[:TAG_BYTES]

    def seal(self, pdu):
        self._counter += 1
        counter = COUNTER.pack(self._counter)
        return pdu + counter + self._tag(self._sends, counter, pdu)

    def open(self, datagram, sender):
        """The PDU inside `datagram` from `sender` (an address, for the messages), or AuthError."""
        try:
            pdu = self._open(datagram, sender)
        except AuthError as exc:
            self.counts[exc.reason] += 1
            raise
        self.counts["accepted"] += 1
        return pdu

    def _open(self, datagram, sender):
        if len(datagram) <= OVERHEAD:
            raise AuthError("missing", f"datagram of {len(datagram)} bytes from {sender} carries no "
                                       "authentication tag")
        pdu, counter_bytes, tag = datagram[:-OVERHEAD], datagram[-OVERHEAD:-TAG_BYTES], datagram[-TAG_BYTES:]
        if not hmac.compare_digest(tag, self._tag(self._receives, counter_bytes, pdu)):
            raise AuthError("bad", f"datagram from {sender} has a wrong authentication tag")
        (counter,) = COUNTER.unpack(counter_bytes)
        verdict = self.window.admit(counter)
        if verdict == "duplicate":
            raise AuthError("duplicate", f"datagram from {sender} repeats counter {counter}, already accepted")
        if verdict == "stale":
            raise AuthError("stale", f"datagram from {sender} has counter {counter}, "
                                     f"{self.window.highest - counter} below the newest accepted")
        if verdict == "late":
            self.counts["late"] += 1
        return pdu
