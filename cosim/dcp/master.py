"""`DcpUnit`: the master side of one remote DCP 1.0 slave, described by its DCPX, as a Unit.

The FMI calls of the master map onto the standard's sequence (DCP 1.0 section 4; DCP.md):

  construction   INF_state: the slave must answer (and be ALIVE), else a clear error
  setup          STC_register; CFG_time_res, CFG_steps, CFG_input, CFG_output, CFG_scope and
                 CFG_source/target_network_information for every data_id (each RSP_ack awaited);
                 the scenario's parameters then go as CFG_parameter (still in CONFIGURATION)
  enter_init     STC_prepare, STC_configure (-> CONFIGURED), the inputs as DAT_input_output
  reads in init  STC_initialize -> INITIALIZED, STC_send_outputs -> SENDING_I, DAT, CONFIGURED
                 (again whenever an input changed since)
  exit_init      the inputs, STC_run -> SYNCHRONIZING -> SYNCHRONIZED, STC_run -> RUNNING
  do_step NRT    DAT inputs, STC_do_step -> RSP_ack, COMPUTING, COMPUTED; STC_send_outputs ->
                 RSP_ack, SENDING_D, DAT outputs, RUNNING
  do_step SRT    DAT inputs every step; the latest outputs received are used (zero-order hold),
                 never waiting for them
  terminate      STC_stop -> STOPPED, STC_deregister -> ALIVE

Control PDUs count up by one from the STC_register's sequence id (the INF_state before it uses the
id before), all from one socket; data PDUs count per data_id. Values travel as the DCPX's data types,
float64 for Reals, so that NRT results are bit-identical to a local run.

Faults. Set-up, initialisation and the first step may take `startup_timeout` s (a unit that compiles
its kernels or unpacks an FMU); a set-up request unanswered for RESEND_S goes again with its sequence
id (`_pump_resending`). NRT: each later step has a deadline of `deadline_steps` communication
steps of wall time; when it
passes without the answer the slave counts as silent for the step, INF_state asks where it is and
the cycle resumes from there (a lost STC_do_step is sent again, a lost DAT output is held); after
`hold_steps` + 1 silent windows the run stops. SRT: a step without fresh outputs holds the last ones
(counted late); more than `hold_steps` in a row stop the run. Data PDUs are counted by sequence id:
lost (a gap), duplicated (seen again), out of order (older than the newest, arriving after a gap was
counted: it is then no longer lost, and not used). A NTF_state_changed to ALIVE or an error state,
or a NACK of a PDU not allowed in the slave's state (the slave restarted and lost our registration),
stops the run with a UnitError naming the unit, the time and what happened. `counters()` gives all
counts for an observer's summary.
"""
import socket
from fractions import Fraction
import statistics
import struct
import sys
import time as wallclock
import uuid as uuidlib

import numpy as np

from ..errors import CosimError
from ..units.base import Unit, UnitError, check_fmi_type
from . import dcpx
from . import pdu as P
from .auth import TO_SLAVE, AuthError, Authenticator
from .pdu import DataType, Error, OpMode, PduError, PduType, State

TICKS_PER_SECOND = 10**9
MODES = {"nrt": OpMode.NRT, "srt": OpMode.SRT}
DCP_ID = 1
# Linux's SO_TIMESTAMPNS (asm-generic/socket.h; not in Python's socket module): every datagram received
# carries the kernel's CLOCK_REALTIME time of its arrival, as struct timespec, in an SCM_TIMESTAMPNS
# control message of the same number. An SRT link times its outputs by it, not by when the master reads.
SO_TIMESTAMPNS = 35
TIMESPEC = struct.Struct("@qq")
BUNCHED = 0.25            # SRT: an output within this fraction of its period after the previous one is bunched
RESEND_S = 0.2            # a set-up request unanswered this long goes again, with the same sequence id


def choose_resolution(desc, step, mode, resolution=None):
    """(numerator, denominator, steps) with steps x numerator / denominator = `step` exactly: the
    coarsest resolution that represents the step within the description's step limits, among its fixed
    resolutions if it has any, else among all it offers (listed and ranges). Not simply the recommended
    one: a DCPLib slave recommending 1 ms ticks a thread per ms, which a loaded machine cannot keep."""
    ticks = round(step * TICKS_PER_SECOND)
    limits = desc.nrt_steps if mode == OpMode.NRT else desc.output_steps
    fixed = [(n, d) for n, d, is_fixed, _ in desc.resolutions if is_fixed]
    candidates = fixed or [(n, d) for n, d, _, _ in desc.resolutions]
    if not fixed:
        for low, high, d in desc.resolution_ranges:
            if (ticks * d) % TICKS_PER_SECOND == 0 and low <= ticks * d // TICKS_PER_SECOND <= high:
                candidates.append((ticks * d // TICKS_PER_SECOND, d))
    feasible = []
    for n, d in candidates:
        if n > 0 and (ticks * d) % (n * TICKS_PER_SECOND) == 0:
            steps = ticks * d // (n * TICKS_PER_SECOND)
            _, _, low, high = limits
            if low <= steps <= high and desc.output_steps[2] <= steps <= desc.output_steps[3]:
                feasible.append((n, d, steps))
    if resolution is not None:                  # the scenario's choice, if the slave offers it
        wanted = Fraction(round(resolution * TICKS_PER_SECOND), TICKS_PER_SECOND)
        feasible = [f for f in feasible if Fraction(f[0], f[1]) == wanted]
        if not feasible:
            raise CosimError(f"the resolution {resolution:g} s is not one the slave offers for the step {step:g} s "
                             "within its step limits", where=str(desc.path),
                             hint="leave `resolution:` out (the master picks the coarsest that fits) or give "
                                  "one of the DCPX's TimeRes")
    if feasible:
        return max(feasible, key=lambda f: Fraction(f[0], f[1]))       # the first of equals
    offered = ", ".join(f"{n}/{d} s" for n, d in candidates) or "none"
    raise CosimError(f"the step {step:g} s is not a whole number of the slave's time resolutions ({offered}) "
                     "within its step limits", where=str(desc.path),
                     hint="choose a scenario step the device supports (see TimeRes and the steps in its DCPX)")


class DcpUnit(Unit):
    """A remote DCP slave at host:port, described by the DCPX at `path`."""

    outputs_follow_inputs = False    # DCP 1.0 sends outputs only after a step (STC_send_outputs)

    def __init__(self, name, path, step, host=None, port=None, mode="nrt", key=None, hold_steps=0,
                 deadline_steps=100, reach_timeout=1.0, startup_timeout=30.0, max_age_steps=None,
                 resolution=None, timing="continue", reply_to=None):
        self.name = name
        self.desc = dcpx.read(path)
        self.host = host or self.desc.host or "127.0.0.1"
        self.port = port if port is not None else self.desc.port
        if self.port is None:
            raise CosimError(f"the DCPX {str(path)!r} gives no Control port", hint="give `port:` in the scenario")
        self.mode = MODES[mode]
        if self.mode not in self.desc.op_modes:
            raise CosimError(f"the slave does not offer {mode.upper()} (its DCPX offers "
                             f"{', '.join(m.name for m in sorted(self.desc.op_modes))})",
                             hint="choose `mode:` among the operating modes of the DCPX")
        self.step = step
        self.numerator, self.denominator, self.steps = choose_resolution(self.desc, step, self.mode, resolution)
        self.hold_steps = hold_steps
        self.max_age_steps = max_age_steps     # SRT: a step using an older sample counts as `aged`
        self.timing = timing                   # SRT: a flagged step (aged, bunched) is counted or ends the run
        self.deadline = max(deadline_steps * step, 0.02)
        self._wait = max(startup_timeout, self.deadline)   # until the first step is done: set-up, JIT
        self.variables = self.desc.unit_variables()
        self.auth = None if key is None else Authenticator(key, TO_SLAVE)
        try:
            self.address = (socket.gethostbyname(self.host), int(self.port))
            self.reply_to = None if reply_to is None else (socket.gethostbyname(reply_to[0]), int(reply_to[1]))
        except OSError as exc:
            raise CosimError(f"cannot resolve the DCP slave's host {self.host!r}: {exc}") from None
        # where the slave takes its inputs: its own control address (its DCPX), whatever address the
        # master sends to (a proxy or a NAT between them forwards there)
        own_host = self.desc.host if self.desc.host not in (None, "", "0.0.0.0") else None
        self.slave_data = (socket.gethostbyname(own_host) if own_host else self.address[0],
                           int(self.desc.port) if self.desc.port is not None else self.address[1])
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1" if self.address[0].startswith("127.") else "0.0.0.0", 0))
        self.sock.connect(self.address)      # the source address the slave sees, for the target info
        self._local = self.sock.getsockname()
        self._stamped = False                  # the kernel stamps arrivals (Linux), see _pump
        if self.mode == OpMode.SRT:
            try:
                self.sock.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
                self._stamped = sys.platform.startswith("linux")
            except OSError:
                pass
        self._now = wallclock.time if self._stamped else wallclock.monotonic   # the stamps' clock
        self._layout()
        self._seq = 0
        self._time = None
        self.slave_state = None
        self.registered = False
        self._responses = {}
        self._open = set()           # sequence ids of requests not answered yet: an answer to no other is stale
        self._unawaited = set()      # sequence ids of INF_state sent without waiting (SRT)
        self._last_inputs = []       # the DAT PDUs of the last inputs sent, to send again (keyed NRT)
        self._seen = set()
        self._reset_counters()
        self._probe(reach_timeout)

    @property
    def source(self):
        return f"dcp://{self.address[0]}:{self.address[1]} ({self.desc.path})"

    # -- layout of the data ids -----------------------------------------------------------------------

    def _layout(self):
        """Inputs, then outputs, in data_ids of at most what fits one PDU under MAX_PDU and, as DCPLib
        builds its output PDUs in a 900-byte buffer, at most MAX_PAYLOAD bytes of payload (112 Float64)."""
        room = min(P.MAX_PDU - 5 - (0 if self.auth is None else 24), P.MAX_PAYLOAD)
        by_causality = {c: [v for v in self.desc.variables if v.causality == c] for c in ("input", "output")}
        self.data_ids = {"input": [], "output": []}      # [(data_id, [DcpVariable])]
        data_id = 1
        for causality, variables in by_causality.items():
            chunk, used = [], 0
            for v in variables:
                size = P.type_size(v.data_type) or 256
                if chunk and used + size > room:
                    self.data_ids[causality].append((data_id, chunk))
                    data_id, chunk, used = data_id + 1, [], 0
                chunk.append(v)
                used += size
            if chunk:
                self.data_ids[causality].append((data_id, chunk))
                data_id += 1
        self.in_codecs = {d: P.PayloadCodec([v.data_type for v in vs]) for d, vs in self.data_ids["input"]}
        self.out_codecs = {d: P.PayloadCodec([v.data_type for v in vs]) for d, vs in self.data_ids["output"]}
        self.out_vrs = {d: [v.vr for v in vs] for d, vs in self.data_ids["output"]}
        self.values = {v.vr: (v.start if v.start is not None else _zero(v)) for v in self.desc.variables}
        self._data_seq = {}
        self._dirty = True
        self._outputs_read = False

    def _reset_counters(self):
        self.count = {"steps": 0, "pdus_sent": 0, "pdus_received": 0, "outputs_received": 0, "lost": 0,
                      "duplicated": 0, "out_of_order": 0, "late": 0, "max_consecutive_late": 0, "silent": 0,
                      "nacks": 0, "malformed": 0, "dropped": 0, "resent": 0, "internal": 0,
                      "bursts": 0, "max_burst": 0, "aged": 0, "unsolicited": 0, "stale_answers": 0}
        self._resent = set()
        self._awaited = set()           # NRT: output data_ids an STC_send_outputs asked for, not yet received
        self._newest = {}
        self._missing = {}
        self._fresh = set()
        self._late_run = 0
        self.round_trips = []
        self._arrived = {}              # data_id -> arrival of its newest output (SRT timing, clock `_now`)
        self._output_count = {}         # data_id -> its outputs of the run so far, less one (by sequence id)
        self._origin = {}               # data_id -> when its output 0 of the run was due
        self._produced = {}             # data_id -> when its newest output was due
        self._sent_at = {}              # control seq -> monotonic time sent (round trips)
        self.latency = float("inf")     # s: half the fastest control round trip
        self._bunch = {}                # data_id -> outputs in its current bunch (arrived < BUNCHED periods apart)
        self._bunched_this_step = 0     # the largest bunch that grew in this step (0: none)
        self._settled = False           # SRT: a step has had every output; flags before it are the start-up's
        self._stamp = None
        self.arrival_intervals = []     # s between consecutive outputs of a data_id
        self.sample_ages = []           # steps: age of the newest output at each SRT step

    def counters(self):
        """Every count of the run so far, the NRT round-trip figures (s) and, in SRT, the timing of the
        slave's outputs: their inter-arrival times (s), the age of the sample each step used (in steps),
        and the bursts (steps that saw an output arrive less than BUNCHED of a period after the one
        before it; max_burst the longest such run), for a summary."""
        result = dict(self.count)
        if self.auth is not None:
            result["auth"] = dict(self.auth.counts)
        for key, values in (("round_trip_s", self.round_trips), ("arrival_interval_s", self.arrival_intervals),
                            ("sample_age_steps", self.sample_ages)):
            if values:
                ordered = sorted(values)
                result[key] = {"median": statistics.median(ordered),
                               "p99": ordered[min(len(ordered) - 1, int(0.99 * len(ordered)))],
                               "max": ordered[-1]}
        return result

    # -- sending and receiving ------------------------------------------------------------------------

    def _send(self, message):
        raw = P.encode(message)
        if self.auth is not None:
            raw = self.auth.seal(raw)
        try:
            self.sock.send(raw)
        except OSError as exc:
            raise UnitError(self.name, message.type.name, self._time, f"cannot send to the DCP slave at "
                                                                     f"{self._where()}: {exc}") from None
        self.count["pdus_sent"] += 1

    def _where(self):
        return f"{self.address[0]}:{self.address[1]}"

    def _control(self, pdu_type, **fields):
        """Send one request with the next sequence id; returns the id."""
        seq = self._seq
        self._seq = (self._seq + 1) & 0xFFFF
        self._last_request = P.make(pdu_type, seq=seq, receiver=DCP_ID, **fields)
        self._responses.pop(seq, None)      # an answer left from the last time this id went round
        if len(self._open) > 256:
            self._open.clear()
        self._open.add(seq)
        if pdu_type == PduType.STC_send_outputs:
            self._awaited.update(self.out_codecs)
        if len(self._sent_at) > 64:
            self._sent_at.clear()
        self._sent_at[seq] = wallclock.monotonic()
        self._send(self._last_request)
        return seq

    def _pump_resending(self, seq, expect, done, deadline):
        """`_pump` for a set-up request `seq` (the last sent): UDP may lose the request or its answer, so
        every RESEND_S without an answer the same PDU goes again with the same id. A slave that had
        accepted it NACKs the copy INVALID_SEQUENCE_ID expecting seq + 1, which `_receive` takes as the
        lost ACK; an ACK whose state notification `expect` was lost is settled by asking the state."""
        message = self._last_request
        while True:
            if self._pump(done, min(deadline, wallclock.monotonic() + RESEND_S)):
                return True
            if wallclock.monotonic() >= deadline:
                return False
            if seq not in self._responses:
                self._resent.add(seq)
                self._send(message)
                self.count["resent"] += 1
            elif expect and self._ask_state(RESEND_S) in expect:
                self._seen.update(expect)

    def _pump(self, until, deadline):
        """Receive and process datagrams until `until()` is true (True) or the deadline passes (False);
        a deadline of 0 only drains what is waiting."""
        while True:
            if until():
                return True
            remaining = deadline - wallclock.monotonic()
            if remaining <= 0:
                self.sock.settimeout(0.0)
            else:
                self.sock.settimeout(remaining)
            try:
                if self._stamped:
                    data, control, _, _ = self.sock.recvmsg(65535, socket.CMSG_SPACE(TIMESPEC.size))
                    self._stamp = _arrival(control)
                else:
                    data = self.sock.recv(65535)
            except (BlockingIOError, socket.timeout):
                return until()
            except OSError:                    # ICMP port unreachable: nobody listens there
                if remaining <= 0:
                    return until()
                wallclock.sleep(min(0.01, max(remaining, 0)))
                continue
            self._receive(data)

    def _receive(self, data):
        """Process one datagram from the slave's address: whatever its bytes, it is used, counted as
        malformed or dropped; a handling error is counted (`internal`) and never ends the run."""
        self.count["pdus_received"] += 1
        try:
            self._handle(data)
        except Exception:                  # a case the checks missed: the datagram is dropped
            self.count["internal"] += 1

    def _handle(self, data):
        if self.auth is not None:
            try:
                data = self.auth.open(data, self.address)
            except AuthError:                  # counted by the authenticator (`auth` in counters())
                return
        try:
            message = P.decode(data)
        except PduError:
            self.count["malformed"] += 1
            return
        t = message.type
        if t in (PduType.RSP_ack, PduType.RSP_nack, PduType.RSP_state_ack, PduType.RSP_error_ack):
            if message.seq not in self._open and message.seq not in self._unawaited:
                self.count["stale_answers"] += 1   # e.g. to the copy of a request answered before
                return
            if (t == PduType.RSP_nack and message.seq in self._resent and message.error == Error.INVALID_SEQUENCE_ID
                    and message.exp_seq == (message.seq + 1) & 0xFFFF):
                if message.seq not in self._responses:     # the copy of a request already accepted
                    self._responses[message.seq] = P.make(PduType.RSP_ack, seq=message.seq, sender=message.sender)
                return                                     # the request's own answer may still come
            self._open.discard(message.seq)
            sent = self._sent_at.pop(message.seq, None)
            if sent is not None:                   # the link's one-way latency: half the fastest round trip
                self.latency = min(self.latency, (wallclock.monotonic() - sent) / 2)
            if message.seq in self._unawaited:
                self._unawaited.discard(message.seq)
            else:
                self._responses[message.seq] = message
            if t == PduType.RSP_state_ack:
                self.slave_state = message.state
            if t == PduType.RSP_nack:
                self.count["nacks"] += 1
        elif t == PduType.NTF_state_changed:
            self.slave_state = message.state
            self._seen.add(message.state)
        elif t == PduType.DAT_input_output and message.data_id in self.out_codecs:
            self._data(message)
        else:
            self.count["dropped"] += 1

    def _data(self, message):
        """Count a data PDU by its sequence id; apply it if it is the newest of its data_id. In NRT an
        output nobody asked for is counted and dropped before its sequence id counts (DCP 1.0: NRT
        outputs only answer STC_send_outputs), so that it cannot push the real answer aside."""
        d, seq = message.data_id, message.seq
        if self.mode == OpMode.NRT and d not in self._awaited:
            self.count["unsolicited"] += 1
            return
        newest = self._newest.get(d)
        missing = self._missing.setdefault(d, set())
        ahead = 1
        if newest is not None:
            ahead = (seq - newest) & 0xFFFF
            if ahead == 0:
                self.count["duplicated"] += 1
                return
            if ahead >= 0x8000:                  # older than the newest
                if seq in missing:
                    missing.discard(seq)
                    self.count["out_of_order"] += 1
                    self.count["lost"] -= 1
                else:
                    self.count["duplicated"] += 1
                return
            if ahead > 1:
                self.count["lost"] += ahead - 1
                missing.update((newest + k) & 0xFFFF for k in range(1, ahead))
                if len(missing) > 4096:
                    missing.clear()
        try:
            values = self.out_codecs[d].unpack(message.payload)
        except PduError:
            self.count["malformed"] += 1
            return
        self._newest[d] = seq
        self._awaited.discard(d)
        self.count["outputs_received"] += 1
        if self.mode == OpMode.SRT and getattr(self, "phase", None) == "run":
            self._time_output(d, ahead)
        for vr, value in zip(self.out_vrs[d], values):
            self.values[vr] = value
        self._fresh.add(d)

    def _time_output(self, d, ahead):
        """SRT timing of a new output of data_id `d`, `ahead` sequence ids after the last: its arrival
        (the kernel's stamp), the interval since the last and whether it came bunched, and when it was
        produced: the slave's n-th output of the run is due at origin + n periods, where the origin is
        the earliest that any output's arrival minus the link's latency implies (an output can come
        late, never early), so that a slave whose clock falls behind shows outputs growing old."""
        now = self._stamp if self._stamped and self._stamp is not None else self._now()
        if d in self._arrived:
            interval = now - self._arrived[d]
            self.arrival_intervals.append(interval)
            if interval < BUNCHED * self.step:
                self._bunch[d] = self._bunch.get(d, 1) + 1
                self._bunched_this_step = max(self._bunched_this_step, self._bunch[d])
            else:
                self._bunch[d] = 1
        self._arrived[d] = now
        n = self._output_count[d] = self._output_count.get(d, -1) + ahead
        implied = now - (self.latency if self.latency < float("inf") else 0.0) - n * self.step
        self._origin[d] = min(self._origin.get(d, implied), implied)
        self._produced[d] = self._origin[d] + n * self.step

    def _request(self, pdu_type, expect=(), call=None, **fields):
        """A control request answered by RSP_ack, then the NTF states `expect` (in any order of
        arrival); a NACK or silence past the deadline raise UnitError."""
        self._seen = set()
        seq = self._control(pdu_type, **fields)
        deadline = wallclock.monotonic() + self._wait

        def answered():
            return seq in self._responses and (self._responses[seq].type != PduType.RSP_ack or
                                               all(s in self._seen for s in expect))
        ok = self._pump_resending(seq, expect, answered, deadline)
        response = self._responses.pop(seq, None)
        if response is not None and response.type == PduType.RSP_nack:
            self._nacked(pdu_type, response, call)
        if not ok:
            self.count["silent"] += 1
            what = "no answer" if response is None else \
                f"no state {' and '.join(State(s).name for s in expect if s not in self._seen)}"
            raise UnitError(self.name, call or pdu_type.name, self._time,
                            f"the DCP slave at {self._where()} is silent: {what} to {pdu_type.name} within "
                            f"{self._wait:.3g} s" + self._restart_hint())
        return response

    def _nacked(self, pdu_type, response, call):
        error = response.error
        name = error.name if isinstance(error, Error) else f"0x{error:04x}"
        if error == Error.PROTOCOL_ERROR_PDU_NOT_ALLOWED_IN_THIS_STATE and self.registered:
            state = self._ask_state()
            if state == State.ALIVE:
                raise UnitError(self.name, call or pdu_type.name, self._time,
                                f"the DCP slave at {self._where()} restarted: it is ALIVE again and refuses "
                                f"{pdu_type.name} ({name})")
        raise UnitError(self.name, call or pdu_type.name, self._time,
                        f"the DCP slave at {self._where()} refused {pdu_type.name}: RSP_nack {name}")

    def _restart_hint(self):
        return "; it has restarted (ALIVE)" if self.slave_state == State.ALIVE and self.registered else ""

    def _ask_state(self, timeout=None, resend=RESEND_S, sequenced=True):
        """The slave's state from INF_state, or None if it does not answer in time. Unanswered for
        `resend` s, the same request goes again; `sequenced` (the slave counts our ids: all but the probe
        of an ALIVE slave), past `timeout` too until the slave has taken it (an answer, or the NACK of a
        copy), within the unit's wait: a lost INF_state would leave a gap in the sequence ids, and every
        later request would be refused."""
        seq = self._control(PduType.INF_state)
        request = self._last_request
        timeout = self._wait if timeout is None else timeout
        give_up = wallclock.monotonic() + (max(timeout, self._wait) if sequenced else timeout)

        def answered():
            return seq in self._responses and self._responses[seq].type != PduType.RSP_ack
        while not self._pump(answered, min(give_up, wallclock.monotonic() + resend)):
            if seq in self._responses or wallclock.monotonic() >= give_up:
                break                           # taken (its copy was NACKed, its answer lost), or no slave
            self._resent.add(seq)
            self._send(request)
            self.count["resent"] += 1
        self._open.discard(seq)
        response = self._responses.pop(seq, None)
        return response.state if response is not None and response.type == PduType.RSP_state_ack else None

    def _probe(self, timeout):
        """Construction: INF_state, which a slave answers in any state, ten times within `timeout` if
        unanswered (a lossy link); ALIVE is required."""
        state = self._ask_state(timeout, resend=timeout / 10, sequenced=False)
        if state is None:
            self.sock.close()
            keyed = " (with the same shared key)" if self.auth is not None else \
                " (a slave that needs a shared key ignores unauthenticated PDUs)"
            raise CosimError(f"no DCP slave answers at {self._where()}",
                             hint=f"start it first, e.g. `python -m cosim serve thrusters --port {self.port}`"
                                  f"{keyed}, and check host and port")
        if state != State.ALIVE:
            self.sock.close()
            raise CosimError(f"the DCP slave at {self._where()} is in state {State(state).name}, not ALIVE: "
                             "another master may own it", hint="stop that master or restart the slave")

    # -- Unit: set-up and initialisation --------------------------------------------------------------

    def setup(self, start_time, stop_time):
        self._time = start_time
        uuid = uuidlib.UUID(self.desc.uuid).bytes
        self._seen = set()
        seq = self._control(PduType.STC_register, state=State.ALIVE, uuid=uuid, op_mode=self.mode,
                            major=P.DCP_MAJOR, minor=P.DCP_MINOR)
        deadline = wallclock.monotonic() + self._wait
        self._pump_resending(seq, (State.CONFIGURATION,),
                             lambda: seq in self._responses and State.CONFIGURATION in self._seen, deadline)
        response = self._responses.pop(seq, None)
        if response is None or response.type == PduType.RSP_nack:
            detail = "no answer" if response is None else f"RSP_nack {Error(response.error).name}"
            raise UnitError(self.name, "STC_register", self._time, f"the DCP slave at {self._where()} "
                            f"did not accept the registration: {detail}" +
                            ("; the DCPX's uuid is not the slave's" if response is not None and
                             response.error == Error.INVALID_UUID else ""))
        self.registered = True
        self._request(PduType.CFG_time_res, numerator=self.numerator, denominator=self.denominator)
        reply = self.reply_to or self._local          # where the slave's outputs reach this master
        my_ip = P.ip_to_wire(reply[0])
        slave_ip = P.ip_to_wire(self.slave_data[0])
        for data_id, variables in self.data_ids["input"]:
            for pos, v in enumerate(variables):
                self._request(PduType.CFG_input, data_id=data_id, pos=pos, vr=v.vr, data_type=v.data_type)
            self._request(PduType.CFG_scope, data_id=data_id, scope=P.Scope.INITIALIZATION_RUN_NON_REAL_TIME)
            self._request(PduType.CFG_source_network_information, data_id=data_id,
                          protocol=P.TransportProtocol.UDP_IPv4, port=self.slave_data[1], ip=slave_ip)
        for data_id, variables in self.data_ids["output"]:
            self._request(PduType.CFG_steps, steps=self.steps, data_id=data_id)
            for pos, v in enumerate(variables):
                self._request(PduType.CFG_output, data_id=data_id, pos=pos, vr=v.vr)
            self._request(PduType.CFG_scope, data_id=data_id, scope=P.Scope.INITIALIZATION_RUN_NON_REAL_TIME)
            self._request(PduType.CFG_target_network_information, data_id=data_id,
                          protocol=P.TransportProtocol.UDP_IPv4, port=reply[1], ip=my_ip)
        self.phase = "configuration"

    def enter_initialization(self):
        self._request(PduType.STC_prepare, expect=(State.PREPARED,), state=State.CONFIGURATION)
        self._request(PduType.STC_configure, expect=(State.CONFIGURED,), state=State.PREPARED)
        self._flush_inputs()
        self.phase = "initialization"

    def _refresh_initial_outputs(self):
        """Initialisation outputs for the current inputs: STC_initialize, STC_send_outputs. Output DATs
        are not acknowledged, so one lost on the way means the round again (inputs included) after
        RESEND_S, until the set-up deadline."""
        if self._outputs_read and not self._dirty:
            return
        wanted = {d for d, _ in self.data_ids["output"]}
        deadline = wallclock.monotonic() + self._wait
        while True:
            self._flush_inputs()
            self._request(PduType.STC_initialize, expect=(State.INITIALIZED,), state=State.CONFIGURED)
            self._fresh = set()
            self._request(PduType.STC_send_outputs, expect=(State.CONFIGURED,), state=State.INITIALIZED)
            if self._pump(lambda: wanted <= self._fresh, min(deadline, wallclock.monotonic() + RESEND_S)):
                break
            if wallclock.monotonic() >= deadline:
                self.count["silent"] += 1
                raise UnitError(self.name, "STC_send_outputs", self._time, f"the DCP slave at {self._where()} "
                                f"sent no outputs within {self._wait:.3g} s")
            self.count["resent"] += 1
        self._outputs_read = True

    def exit_initialization(self):
        """STC_run twice (CONFIGURED -> SYNCHRONIZED -> RUNNING). The outputs the master reads before the
        first step are those of the initialisation phase: one more STC_initialize / STC_send_outputs
        round first if inputs changed since the last (DCP 1.0 sends outputs only when asked)."""
        self._refresh_initial_outputs()
        self._request(PduType.STC_run, expect=(State.SYNCHRONIZED,), state=State.CONFIGURED, start_time=0)
        self._request(PduType.STC_run, expect=(State.RUNNING,), state=State.SYNCHRONIZED, start_time=0)
        self.phase = "run"

    # -- Unit: values ---------------------------------------------------------------------------------

    def _flush_inputs(self):
        """Every input data_id as a DAT_input_output (the slave applies it when it arrives)."""
        self._last_inputs = []
        for data_id, variables in self.data_ids["input"]:
            payload = self.in_codecs[data_id].pack([self.values[v.vr] for v in variables])
            seq = self._out_seq(data_id)
            self._last_inputs.append(P.make(PduType.DAT_input_output, payload, seq=seq, data_id=data_id))
            self._send(self._last_inputs[-1])
        self._dirty = False

    def _resend_inputs(self):
        """The last inputs again, with their sequence ids: a slave that has them drops the copies."""
        for message in self._last_inputs:
            self._send(message)

    def _out_seq(self, data_id):
        seq = self._data_seq.get(data_id, 0)
        self._data_seq[data_id] = (seq + 1) & 0xFFFF
        return seq

    def _check_vrs(self, vrs, call):
        missing = [vr for vr in vrs if vr not in self.values]
        if missing:
            raise UnitError(self.name, call, self._time, f"value references {missing} are not in the DCPX")

    def getter(self, fmi_type):
        check_fmi_type(fmi_type)

        def get(vrs):
            if getattr(self, "phase", None) == "initialization":
                self._refresh_initial_outputs()
            self._check_vrs(vrs, f"get {fmi_type}")
            return [self.values[vr] for vr in vrs]
        return get

    def setter(self, fmi_type):
        check_fmi_type(fmi_type)
        kinds = {v.vr: v for v in self.desc.variables}

        def put(vrs, values):
            self._check_vrs(vrs, f"set {fmi_type}")
            for vr, value in zip(vrs, values):
                v = kinds[vr]
                if v.causality == "parameter":
                    self._set_parameter(v, value)
                elif v.causality == "input":
                    self.values[vr] = int(value) if v.fmi_type == "Boolean" else value
                    self._dirty = True
                else:
                    raise UnitError(self.name, f"set {fmi_type}", self._time, f"{v.name} is an output")
        return put

    def _set_parameter(self, v, value):
        if getattr(self, "phase", None) != "configuration":
            raise UnitError(self.name, "CFG_parameter", self._time, f"parameter {v.name} of a DCP unit can only "
                            "be set before initialisation (CFG_parameter)")
        payload = P.PayloadCodec([v.data_type]).pack([int(value) if v.fmi_type == "Boolean" else value])
        self._request(PduType.CFG_parameter, payload, vr=v.vr, data_type=v.data_type)
        self.values[v.vr] = value

    def real_reader(self, vrs):
        vrs = list(vrs)
        self._check_vrs(vrs, "get Real")

        def read():
            if getattr(self, "phase", None) == "initialization":
                self._refresh_initial_outputs()
            return np.array([self.values[vr] for vr in vrs], dtype=float)
        return read

    def real_writer(self, vrs):
        vrs = list(vrs)
        put = self.setter("Real")
        return lambda values: put(vrs, values.tolist())

    # -- Unit: stepping -------------------------------------------------------------------------------

    def do_step(self, time, step):
        self._time = time
        self.count["steps"] += 1
        if self.mode == OpMode.NRT:
            started = wallclock.perf_counter()
            self._nrt_step()
            self.round_trips.append(wallclock.perf_counter() - started)
            self._wait = self.deadline
        else:
            self._srt_step()
            self._wait = self.deadline

    def _nrt_step(self):
        """The NRT cycle, resumed from where the slave is after each silent window."""
        if self.auth is not None:
            return self._keyed_nrt_step()
        self._flush_inputs()
        phase = "do_step"
        windows = 0
        while True:
            if phase == "do_step":
                self._seen, self._fresh = set(), set()
                seq = self._control(PduType.STC_do_step, state=State.RUNNING, steps=self.steps)
                done = self._step_wait(seq, (State.COMPUTED,), "STC_do_step")
                if done:
                    phase = "send_outputs"
                    continue
            else:
                self._seen = set()
                wanted = {d for d, _ in self.data_ids["output"]}
                seq = self._control(PduType.STC_send_outputs, state=State.COMPUTED)
                done = self._step_wait(seq, (State.RUNNING,), "STC_send_outputs", wanted)
                if done:
                    return
            windows += 1
            self.count["silent"] += 1
            if windows > self.hold_steps:
                raise UnitError(self.name, "do_step", self._time,
                                f"the DCP slave at {self._where()} is silent: no answer within {windows} "
                                f"deadline(s) of {self._wait:.3g} s (hold_steps {self.hold_steps})")
            state = self._ask_state()
            if state is None:
                continue                        # no answer either: the same request again
            self._check_state(state)
            if state == State.COMPUTED:
                phase = "send_outputs"
            elif state == State.RUNNING and phase == "send_outputs":
                self.count["late"] += 1         # the outputs were sent and lost: the last ones are held
                return
            elif state == State.RUNNING:
                phase = "do_step"

    def _keyed_nrt_step(self):
        """The NRT cycle of an authenticated session: each request waited for with `_recover` until it is
        done, within the deadline of hold_steps + 1 windows; then the slave is silent."""
        deadline = wallclock.monotonic() + self._wait * (self.hold_steps + 1)
        self._flush_inputs()
        self._seen, self._fresh = set(), set()
        cycle = ((PduType.STC_do_step, State.RUNNING, (State.COMPUTED,), "STC_do_step", ()),
                 (PduType.STC_send_outputs, State.COMPUTED, (), "STC_send_outputs",   # RUNNING as it sends them
                  {d for d, _ in self.data_ids["output"]}))
        for pdu_type, state, reached, call, wanted in cycle:
            self._seen = set()
            seq = self._control(pdu_type, state=state, **({"steps": self.steps} if pdu_type == PduType.STC_do_step
                                                          else {}))
            if not self._step_wait(seq, reached, call, wanted, deadline):
                self.count["silent"] += 1
                raise UnitError(self.name, "do_step", self._time,
                                f"the DCP slave at {self._where()} is silent: {call} not done within "
                                f"{self.hold_steps + 1} deadline(s) of {self._wait:.3g} s (hold_steps "
                                f"{self.hold_steps})")

    def _step_wait(self, seq, states, call, wanted=(), deadline=None):
        """Wait for the answer to the step request `seq`, the states and the outputs `wanted`, until the
        deadline; an authenticated session recovers on the way (`_recover`). Whether all came."""
        deadline = wallclock.monotonic() + self._wait if deadline is None else deadline
        request = self._last_request

        def reached():
            return all(s in self._seen for s in states) and set(wanted) <= self._fresh

        def done():                 # authenticated: the state or outputs reached prove the request arrived
            return (seq in self._responses or self.auth is not None) and reached()
        if self.auth is None:
            self._pump(done, deadline)
        else:
            while not self._pump(done, min(deadline, wallclock.monotonic() + RESEND_S)) and \
                    wallclock.monotonic() < deadline:
                seq, request = self._recover(seq, request, states, call, wanted, deadline)
        response = self._responses.pop(seq, None)
        if response is not None and response.type == PduType.RSP_nack:
            self._nacked(PduType.STC_do_step if call == "STC_do_step" else PduType.STC_send_outputs,
                         response, "do_step")
        self._check_state(self.slave_state)
        return (response is not None or self.auth is not None) and reached()

    def _recover(self, seq, request, states, call, wanted, deadline):
        """One step of an authenticated NRT cycle left unfinished for RESEND_S: the inputs again (the
        slave steps only once it has them, docs/hil.md), the request again if unanswered, else the state
        asked, and the outputs asked again if the slave sent them but they were lost (an authenticated
        slave sends its last outputs again on STC_send_outputs in RUNNING). (seq, request) to wait for."""
        if call == "STC_do_step":
            self._resend_inputs()
        if seq not in self._responses:
            self._resent.add(seq)
            self._send(request)
            self.count["resent"] += 1
            return seq, request
        if call == "STC_send_outputs":          # taken (the slave answers it at once): the outputs were lost
            self._responses.pop(seq, None)
            seq = self._control(PduType.STC_send_outputs, state=State.RUNNING)
            self.count["resent"] += 1
            return seq, self._last_request
        state = self._ask_state(max(3 * RESEND_S, deadline - wallclock.monotonic()))
        self._check_state(state)
        if state in states:
            self._seen.add(state)
        return seq, request

    def _check_state(self, state):
        if state == State.ALIVE:
            raise UnitError(self.name, "do_step", self._time, f"the DCP slave at {self._where()} restarted: "
                                                              "its state is ALIVE again")
        if state in (State.ERROR_HANDLING, State.ERROR_RESOLVED):
            raise UnitError(self.name, "do_step", self._time, f"the DCP slave at {self._where()} went to "
                                                              f"{State(state).name} (its watchdog or its unit)")

    def _srt_step(self):
        """Send the inputs, take whatever outputs arrived (zero-order hold), never wait; note the age of
        the sample used and whether outputs came bunched (a burst: arrived less than BUNCHED of a period
        after the previous one, by the kernel's stamps, so that a master that was itself late and reads
        many at once sees no burst). Once a step has had all its outputs (the start-up is left alone),
        a flagged step is counted (`aged`, `bursts`) and, under `timing: stop`, ends the run."""
        self._flush_inputs()
        self._bunched_this_step = 0
        self._pump(lambda: False, 0)
        self._check_state(self.slave_state)
        wanted = {d for d, _ in self.data_ids["output"]}
        flags = []
        aged = False
        if self._produced:
            age = (self._now() - min(self._produced.values())) / self.step
            self.sample_ages.append(age)
            aged = self.max_age_steps is not None and age > self.max_age_steps
            if aged:
                flags.append(f"its newest outputs are {age:.1f} steps old (max_age_steps {self.max_age_steps:g})")
        if self._bunched_this_step:
            flags.append(f"{self._bunched_this_step} outputs arrived in a burst (less than {BUNCHED:g} of a "
                         f"{1e3 * self.step:g} ms period apart)")
        if flags and self._settled:          # the start-up (until a step has had every output) is not flagged
            self.count["aged"] += aged
            if self._bunched_this_step:
                self.count["bursts"] += 1
                self.count["max_burst"] = max(self.count["max_burst"], self._bunched_this_step)
            if self.timing == "stop":
                raise UnitError(self.name, "do_step", self._time, f"the real-time link to the DCP slave at "
                                f"{self._where()} slipped: {'; '.join(flags)}; the run stopped (timing: stop)")
        if wanted <= self._fresh:
            self._late_run = 0
            self._settled = True
        else:
            self.count["late"] += 1
            self._late_run += 1
            if self._late_run == 1:               # where is the slave? answered in a later drain
                self._unawaited.add(self._control(PduType.INF_state))
            self.count["max_consecutive_late"] = max(self.count["max_consecutive_late"], self._late_run)
            if self._late_run > self.hold_steps:
                raise UnitError(self.name, "do_step", self._time,
                                f"no outputs from the DCP slave at {self._where()} for {self._late_run} steps "
                                f"(hold_steps {self.hold_steps}): the last values were held, then the run "
                                "stopped")
        self._fresh = set()

    def terminate(self):
        """STC_stop and STC_deregister as far as the slave answers; never raises."""
        if self.sock.fileno() < 0:
            return
        try:
            if self.registered and self.slave_state not in (None, State.ALIVE):
                self._wait = min(self.deadline, 0.5)
                state = self._ask_state()
                if state not in (State.STOPPED, State.ERROR_RESOLVED, State.CONFIGURATION, State.ALIVE, None):
                    self._request(PduType.STC_stop, expect=(State.STOPPED,), state=state)
                    state = State.STOPPED
                if state in (State.STOPPED, State.ERROR_RESOLVED, State.CONFIGURATION):
                    self._request(PduType.STC_deregister, expect=(State.ALIVE,), state=state)
        except CosimError:
            pass
        finally:
            self.registered = False
            self.sock.close()


def _arrival(control):
    """The kernel's arrival time (s, CLOCK_REALTIME) in a datagram's SCM_TIMESTAMPNS message, or None."""
    for level, kind, data in control:
        if level == socket.SOL_SOCKET and kind == SO_TIMESTAMPNS and len(data) >= TIMESPEC.size:
            seconds, nanoseconds = TIMESPEC.unpack_from(data)
            return seconds + 1e-9 * nanoseconds
    return None


def _zero(v):
    return "" if v.data_type == DataType.string else 0.0 if v.fmi_type == "Real" else 0
