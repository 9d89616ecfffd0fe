"""Authentication of DCP PDUs with a shared key: our extension, appended after the standard PDU.

DCP 1.0 has no security of its own (the standard leaves it to the network). With a shared key, every
datagram is

    standard PDU | counter u64 little-endian | tag 16 bytes

where tag = HMAC-SHA256(key, direction | counter | PDU) truncated to 16 bytes (RFC 2104; truncation
as RFC 4868 allows), direction b"M>S" from master to slave and b"S>M" back, so that a PDU cannot be
reflected to its sender. Each sender's counter increases strictly with every datagram it sends; it
starts from the sender's wall clock in nanoseconds, so that a restarted sender continues above
every counter it used before. A receiver keeps the highest counter it accepted per sender address
and rejects anything at or below it (a replay), as well as a missing or wrong tag; such a datagram
is counted and never decoded. Without a key the PDUs are plain DCP, which is what DCPLib speaks.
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


class AuthError(ValueError):
    """A datagram refused by the authentication: `reason` is 'missing', 'bad' or 'replayed'."""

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


class Authenticator:
    """Seals outgoing PDUs and opens incoming ones for one side (`sends` is TO_SLAVE on the master)."""

    def __init__(self, key, sends):
        self._key = key
        self._sends = sends
        self._receives = TO_MASTER if sends == TO_SLAVE else TO_SLAVE
        self._counter = time.time_ns()
        self._highest = {}        # sender address -> highest counter accepted

    def _tag(self, direction, counter_bytes, pdu):
        return hmac.new(self._key, direction + counter_bytes + pdu, hashlib.sha256).digest()[:TAG_BYTES]

    def seal(self, pdu):
        self._counter = max(self._counter + 1, time.time_ns())
        counter = COUNTER.pack(self._counter)
        return pdu + counter + self._tag(self._sends, counter, pdu)

    def open(self, datagram, sender):
        """The PDU inside `datagram` from `sender` (an address), or AuthError."""
        if len(datagram) <= OVERHEAD:
            raise AuthError("missing", f"datagram of {len(datagram)} bytes from {sender} carries no "
                                       "authentication tag")
        pdu, counter_bytes, tag = datagram[:-OVERHEAD], datagram[-OVERHEAD:-TAG_BYTES], datagram[-TAG_BYTES:]
        if not hmac.compare_digest(tag, self._tag(self._receives, counter_bytes, pdu)):
            raise AuthError("bad", f"datagram from {sender} has a wrong authentication tag")
        (counter,) = COUNTER.unpack(counter_bytes)
        if counter <= self._highest.get(sender, 0):
            raise AuthError("replayed", f"datagram from {sender} replays counter {counter}")
        self._highest[sender] = counter
        return pdu
