"""A DCP 1.0 slave serving any Unit over UDP/IPv4 (one of our units in process, or an FMU file).

The state machine, the order of the checks on each request and the answers follow the standard
(section 4, state machine; section 5, PDUs) as DCPLib implements them
(include/core/dcp/logic/AbstractDcpManagerSlave.hpp: `stateChangePossible`, `checkForError`, `receive`;
include/slave/dcp/logic/DcpManagerSlave.hpp: the routines that finish a transition):

  1. a datagram of unknown type is dropped; a request for another receiver (once registered) is dropped;
  2. a control PDU must carry the last accepted sequence id + 1, else RSP_nack INVALID_SEQUENCE_ID
     (the id is then not consumed); an accepted id is consumed even if the PDU is NACKed later;
  3. STC_do_step outside NRT and the logging PDUs -> NOT_SUPPORTED_PDU; a wrong length -> INVALID_LENGTH;
  4. a PDU not allowed in the current state -> PROTOCOL_ERROR_PDU_NOT_ALLOWED_IN_THIS_STATE, a state
     transition request whose state_id is not the current state -> INVALID_STATE_ID;
  5. then each PDU's own checks (uuid, op mode, version, resolution, steps, value references, data
     types, network information, complete configuration at STC_prepare), RSP_ack, and the action.

RSP_* go to the sender of the request, NTF_state_changed to the address that registered the slave,
DAT outputs to the CFG_target_network_information of their data_id. Data PDUs are checked against
their configuration and dropped if they do not fit (the standard gives no answer to data); their
sequence ids count per data_id and gaps are only counted.

The Unit's calls: STC_configure sets it up (fmi2SetupExperiment at time 0) and applies the
CFG_parameter values; a DAT_input_output is written to the unit when it arrives (in NRT it arrives
on the control port, so before the STC_do_step that follows it); STC_initialize enters initialisation
mode (once); STC_run leaves it; STC_do_step steps by steps x resolution; STC_send_outputs reads and
sends the outputs; STC_stop terminates the unit. A served unit thus gets the same calls, with the same
values, as in a local run: NRT results are bit-identical.

SRT: from STC_run the slave steps on its own monotonic clock at t0 + k x period (period: the
configured steps of its outputs x resolution) and sends its outputs every period; the model advances
in RUNNING only (in SYNCHRONIZING/SYNCHRONIZED it holds its initial state and sends it). A step that
comes later than one period is counted and the clock is realigned (no burst of catch-up steps).

Watchdog (SRT): no valid PDU from the master for `watchdog` seconds while the slave runs sets every
input to its safe value (its DCPX start value unless given: for the thruster bank n_ref_* = 0 rpm)
before the next steps, logs it and goes to ERROR_HANDLING, then ERROR_RESOLVED (error code
PROTOCOL_ERROR_HEARTBEAT_MISSED). The inputs are zeroed, not the outputs: the drivers then spin the
thrusters down through their own dynamics and the outputs keep telling the truth about the bank
(holding the outputs at zero would report a stopped bank while its propellers still turn). After a
second silent period the slave deregisters itself (back to ALIVE), so that a restarted master can
register it again. In NRT simulation time does not follow the clock, so no watchdog runs.
"""
import selectors
import socket
import time as wallclock
import uuid as uuidlib
from dataclasses import dataclass, field

from ..errors import CosimError
from . import pdu as P
from .auth import REFUSALS, TO_MASTER, AuthError, Authenticator
from .auth import describe as describe_auth
from .pdu import DataType, Error, OpMode, PduError, PduType, State
from .throttle import ThrottledLog

_CONTROL = {PduType.STC_register, PduType.STC_deregister, PduType.STC_prepare, PduType.STC_configure,
            PduType.STC_initialize, PduType.STC_run, PduType.STC_do_step, PduType.STC_send_outputs,
            PduType.STC_stop, PduType.STC_reset}
_INF = {PduType.INF_state, PduType.INF_error, PduType.INF_log}
_CFG = {PduType.CFG_time_res, PduType.CFG_steps, PduType.CFG_input, PduType.CFG_output, PduType.CFG_clear,
        PduType.CFG_target_network_information, PduType.CFG_source_network_information,
        PduType.CFG_parameter, PduType.CFG_tunable_parameter, PduType.CFG_param_network_information,
        PduType.CFG_logging, PduType.CFG_scope}
_DATA = {PduType.DAT_input_output, PduType.DAT_parameter}
_INFO = {PduType.INF_state, PduType.INF_log}
_IN_DATA = _INFO | _DATA


def _allowed():
    """Which PDU each state accepts (AbstractDcpManagerSlave: stateChangePossible)."""
    s = State
    table = {
        s.ALIVE: {PduType.STC_register, PduType.INF_state},
        s.CONFIGURATION: {PduType.STC_deregister, PduType.STC_prepare} | _INFO | _CFG,
        s.PREPARING: {PduType.STC_stop} | _INFO,
        s.PREPARED: {PduType.STC_configure, PduType.STC_stop} | _INFO,
        s.CONFIGURING: {PduType.STC_stop} | _INFO,
        s.CONFIGURED: {PduType.STC_initialize, PduType.STC_stop, PduType.STC_run} | _IN_DATA,
        s.INITIALIZING: {PduType.STC_stop} | _IN_DATA,
        s.INITIALIZED: {PduType.STC_send_outputs, PduType.STC_stop} | _IN_DATA,
        s.SENDING_I: {PduType.STC_stop} | _IN_DATA,
        s.SYNCHRONIZING: {PduType.STC_do_step, PduType.STC_stop} | _IN_DATA,
        s.SYNCHRONIZED: {PduType.STC_run, PduType.STC_do_step, PduType.STC_stop} | _IN_DATA,
        s.RUNNING: {PduType.STC_do_step, PduType.STC_stop} | _IN_DATA,
        s.COMPUTING: {PduType.STC_stop} | _IN_DATA,          # DCPLib: STC_stop, not STC_send_outputs
        s.COMPUTED: {PduType.STC_send_outputs, PduType.STC_stop} | _IN_DATA,
        s.SENDING_D: {PduType.STC_stop} | _IN_DATA,          # DCPLib: STC_stop (checkForError)
        s.STOPPING: set(_IN_DATA),
        s.STOPPED: {PduType.STC_deregister, PduType.STC_reset} | _IN_DATA,
        s.ERROR_HANDLING: {PduType.INF_error} | _IN_DATA,
        s.ERROR_RESOLVED: {PduType.STC_reset, PduType.STC_deregister, PduType.INF_error} | _IN_DATA,
    }
    return table


ALLOWED = _allowed()
_REAL_TIME_STATES = {State.SYNCHRONIZING, State.SYNCHRONIZED, State.RUNNING}
_CLOCKED_STATES = _REAL_TIME_STATES | {State.ERROR_HANDLING, State.ERROR_RESOLVED}

# which source data type may feed which target (AbstractDcpManagerSlave::castAllowed: every value of
# the source fits the target exactly)
_RANGE = {DataType.uint8: (0, 8), DataType.uint16: (0, 16), DataType.uint32: (0, 32), DataType.uint64: (0, 64),
          DataType.int8: (1, 8), DataType.int16: (1, 16), DataType.int32: (1, 32), DataType.int64: (1, 64)}
_FLOAT_MANTISSA = {DataType.float32: 24, DataType.float64: 53}


def cast_allowed(target, source):
    if target == source:
        return True
    if target in _FLOAT_MANTISSA:
        if source in _FLOAT_MANTISSA:
            return _FLOAT_MANTISSA[source] <= _FLOAT_MANTISSA[target]
        return source in _RANGE and _RANGE[source][1] - _RANGE[source][0] < _FLOAT_MANTISSA[target]
    if target in _RANGE and source in _RANGE:
        (t_signed, t_bits), (s_signed, s_bits) = _RANGE[target], _RANGE[source]
        return s_bits < t_bits if (t_signed and not s_signed) else (s_signed == t_signed and s_bits <= t_bits)
    return False


def is_loopback(host):
    try:
        return socket.inet_aton(socket.gethostbyname(host))[0] == 127
    except OSError:
        return False


@dataclass
class Counters:
    """What the slave saw; `as_dict()` for logs and tests."""
    received: int = 0
    auth: dict = field(default_factory=dict)        # the Authenticator's counts (accepted, late, refused...)
    malformed: int = 0
    dropped: int = 0
    nacks: int = 0
    data_gaps: int = 0
    late_steps: int = 0
    watchdog: int = 0
    internal: int = 0               # datagrams whose handling raised: dropped, the slave goes on
    stale_data: int = 0             # data PDUs older than (or as old as) the newest applied: not applied

    @property
    def rejected(self):
        """{reason: datagrams refused by the authentication}."""
        return {reason: self.auth.get(reason, 0) for reason in REFUSALS}

    def as_dict(self):
        return {"received": self.received, "auth": dict(self.auth), "stale_data": self.stale_data,
                "malformed": self.malformed,
                "dropped": self.dropped, "nacks": self.nacks, "data_gaps": self.data_gaps,
                "late_steps": self.late_steps, "watchdog": self.watchdog, "internal": self.internal}


class _Session:
    """Everything one registration configures (cleared by STC_deregister and CFG_clear)."""

    def __init__(self):
        self.time_res = None
        self.steps = {}
        self.inputs = {}            # data_id -> {pos: (vr, source data type)}
        self.outputs = {}           # data_id -> {pos: vr}
        self.tunables = {}          # param_id -> {pos: (vr, source data type)}
        self.scopes = {}
        self.sources = {}           # data_id -> (ip, port) where inputs arrive
        self.targets = {}           # data_id -> (ip, port) where outputs go
        self.param_sources = {}
        self.parameters = []        # (vr, source type, payload) of CFG_parameter, applied at STC_configure


class DcpSlave:
    """Serves `make_unit()` (a new Unit per registration) as the DCP slave described by `desc`."""

    def __init__(self, make_unit, desc, host="127.0.0.1", port=0, key=None, allow_remote=False,
                 watchdog=0.5, safe_values=None, log=print):
        if not is_loopback(host) and not (allow_remote and key):
            raise CosimError(f"refusing to serve on {host}: off loopback a slave needs --allow-remote and a "
                             "shared key", hint="anyone on the network could otherwise command the unit; give "
                                                "--allow-remote --key-file FILE (the master takes the same key)")
        self.make_unit = make_unit
        self.desc = desc
        self.host = host
        self.watchdog = watchdog
        self.log = log
        self.throttled = ThrottledLog(log)          # what a flood of bad datagrams may write
        self.auth = None if key is None else Authenticator(key, TO_MASTER)
        self.counters = Counters(auth={} if self.auth is None else self.auth.counts)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self.sock.bind((host, port))
        except OSError as exc:
            self.sock.close()
            raise CosimError(f"cannot serve on {host}:{port}: {exc.strerror}",
                             hint="choose another --port or stop what uses it") from None
        self.port = self.sock.getsockname()[1]
        self.selector = selectors.DefaultSelector()
        self.selector.register(self.sock, selectors.EVENT_READ)
        self.variables = {v.vr: v for v in desc.variables}
        self.safe_values = {v.vr: (safe_values or {}).get(v.name, v.start) for v in desc.variables
                            if v.causality == "input"}
        self._data_socks = {}
        self._stopped = False
        self._deregister()

    # -- session ------------------------------------------------------------------------------------

    def _deregister(self):
        self.state = State.ALIVE
        self.dcp_id = 0
        self.master = None
        self.last_seq = 0
        self.seq_at_register = 0
        self.op_mode = None
        self.error = Error.NONE
        self.cfg = _Session()
        self._drop_unit()

    def _drop_unit(self):
        unit = getattr(self, "unit", None)
        if unit is not None:
            unit.terminate()
        self.unit = None
        self.in_init = self.exited_init = False
        self.ticks = 0
        self.run_last_exit = None
        self.data_seq_out = {}
        self.data_seq_in = {}
        self.used_inputs = {}           # data_id -> the sequence id of the inputs the last step used
        self.pending_step = None        # an authenticated NRT STC_do_step waiting for its inputs
        self.last_heard = None
        self.safe_since = None
        self.clock = None
        self._close_data_sockets()

    def _close_data_sockets(self):
        for sock in self._data_socks.values():
            self.selector.unregister(sock)
            sock.close()
        self._data_socks = {}

    def close(self):
        self._stopped = True
        self._drop_unit()
        self.selector.close()
        self.sock.close()

    def stop(self):
        """Ask `serve_forever` (in another thread) to return."""
        self._stopped = True

    # -- the loop -----------------------------------------------------------------------------------

    def serve_forever(self):
        while not self._stopped:
            timeout = self._next_timer()
            for key, _ in self.selector.select(timeout):
                try:
                    data, sender = key.fileobj.recvfrom(65535)
                except OSError:
                    continue
                self.handle(data, sender)
            self._timers()

    def _next_timer(self):
        now = wallclock.monotonic()
        deadlines = [now + 0.1]
        if self.clock is not None:
            deadlines.append(self.clock[0])
        if self.last_heard is not None and self.op_mode != OpMode.NRT and self.state in _CLOCKED_STATES:
            deadlines.append(self.last_heard + self.watchdog)
        return max(0.0, min(deadlines) - now)

    def _timers(self):
        now = wallclock.monotonic()
        if self.op_mode not in (None, OpMode.NRT) and self.last_heard is not None and \
                now - self.last_heard >= self.watchdog:
            self._watchdog_fired(now)
        if self.clock is not None and now >= self.clock[0]:
            self._real_time_step(now)

    # -- receiving ----------------------------------------------------------------------------------

    def handle(self, data, sender):
        """Process one datagram from `sender`: whatever its bytes, it is acted on, NACKed or dropped, and
        nothing it contains can stop the slave (a handling error is counted, logged and dropped)."""
        self.counters.received += 1
        try:
            self._handle(data, sender)
        except CosimError:
            raise
        except Exception as exc:           # a case the checks below missed: never out of the receive loop
            self.counters.internal += 1
            self.throttled("internal", sender, f"dcp slave: a datagram from {sender} raised {type(exc).__name__}: "
                                               f"{exc}; dropped")

    def _handle(self, data, sender):
        if self.auth is not None:
            try:
                data = self.auth.open(data, sender)
            except AuthError as exc:
                self.throttled(("rejected", exc.reason), sender, f"dcp slave: rejected: {exc}")
                return
        try:
            message = P.decode(data)
        except PduError as exc:
            self.counters.malformed += 1
            self.throttled(("malformed", exc.error), sender, f"dcp slave: malformed PDU from {sender}: {exc}")
            if exc.head is not None and exc.type is not None and exc.type < PduType.RSP_ack:
                self._reject_malformed(exc, sender)
            return
        if message.type in _DATA:
            self._data(message, sender)
        elif message.type in _CONTROL | _CFG | _INF:
            self._request(message, sender)
        else:
            self.counters.dropped += 1          # responses and notifications are not for a slave

    def _reject_malformed(self, exc, sender):
        """A request of known type and wrong length: NACK INVALID_LENGTH after the receiver and
        sequence checks, as for any other request."""
        seq, receiver = exc.head
        if self.state != State.ALIVE and receiver != self.dcp_id:
            return
        if self.state != State.ALIVE:
            if seq != (self.last_seq + 1) & 0xFFFF:
                return self._nack(seq, Error.INVALID_SEQUENCE_ID, sender)
            self.last_seq = seq
        self._nack(seq, exc.error, sender)

    def _send(self, message, address):
        raw = P.encode(message)
        if self.auth is not None:
            raw = self.auth.seal(raw)
        try:
            self.sock.sendto(raw, address)
        except OSError as exc:
            self.log(f"dcp slave: cannot send {message.type.name} to {address}: {exc}")

    def _ack(self, seq, sender, sender_id=None):
        self._send(P.make(PduType.RSP_ack, seq=seq, sender=self.dcp_id if sender_id is None else sender_id),
                   sender)

    def _nack(self, seq, error, sender, sender_id=None, exp_seq=None):
        self.counters.nacks += 1
        self._send(P.make(PduType.RSP_nack, seq=seq, sender=self.dcp_id if sender_id is None else sender_id,
                          exp_seq=(self.last_seq + 1) & 0xFFFF if exp_seq is None else exp_seq,
                          error=error), sender)

    def _notify(self, state):
        self.state = state
        if self.master is not None:
            self._send(P.make(PduType.NTF_state_changed, sender=self.dcp_id, state=state), self.master)

    def _request(self, m, sender):
        if self.state != State.ALIVE and m.receiver != self.dcp_id:
            self.counters.dropped += 1
            return
        if self.state != State.ALIVE:
            if m.seq == self.last_seq and m.type == PduType.INF_state and self.auth is not None:
                # the copy of the last INF_state (its answer was lost): answered again (our extension)
                return self._send(P.make(PduType.RSP_state_ack, seq=m.seq, sender=self.dcp_id, state=self.state),
                                  sender)
            if m.seq != (self.last_seq + 1) & 0xFFFF:
                return self._nack(m.seq, Error.INVALID_SEQUENCE_ID, sender)
            self.last_seq = m.seq
            if sender == self.master:
                self.last_heard = wallclock.monotonic()
        if m.type == PduType.STC_do_step and self.op_mode != OpMode.NRT or \
                m.type in (PduType.CFG_logging, PduType.INF_log):
            return self._nack(m.seq, Error.NOT_SUPPORTED_PDU, sender)
        if m.type not in ALLOWED[self.state] and not self._outputs_again(m):
            if m.type == PduType.STC_register:
                return self._nack(m.seq, Error.PROTOCOL_ERROR_PDU_NOT_ALLOWED_IN_THIS_STATE, sender, m.receiver,
                                  (m.seq + 1) & 0xFFFF)
            return self._nack(m.seq, Error.PROTOCOL_ERROR_PDU_NOT_ALLOWED_IN_THIS_STATE, sender)
        if m.type in _CONTROL and m.state != self.state:
            if m.type == PduType.STC_register:
                return self._nack(m.seq, Error.INVALID_STATE_ID, sender, m.receiver, (m.seq + 1) & 0xFFFF)
            return self._nack(m.seq, Error.INVALID_STATE_ID, sender)
        if m.type == PduType.INF_state:
            sender_id = m.receiver if self.state == State.ALIVE else self.dcp_id
            return self._send(P.make(PduType.RSP_state_ack, seq=m.seq, sender=sender_id, state=self.state), sender)
        if m.type == PduType.INF_error:
            return self._send(P.make(PduType.RSP_error_ack, seq=m.seq, sender=self.dcp_id, error=self.error),
                              sender)
        if m.type == PduType.STC_register:
            error = self._check_register(m)
            if error != Error.NONE:
                return self._nack(m.seq, error, sender, m.receiver, (m.seq + 1) & 0xFFFF)
            self._ack(m.seq, sender, m.receiver)
            self.dcp_id, self.master, self.op_mode = m.receiver, sender, m.op_mode
            self.last_seq = self.seq_at_register = m.seq
            self.last_heard = wallclock.monotonic()
            self.log(f"dcp slave: registered by {sender[0]}:{sender[1]} as slave {m.receiver}, {m.op_mode.name}")
            return self._notify(State.CONFIGURATION)
        error = self._check(m)
        if error != Error.NONE:
            return self._nack(m.seq, error, sender)
        self._ack(m.seq, sender)
        try:
            self._act(m)
        except CosimError as exc:
            self._fail(exc)

    def _outputs_again(self, m):
        """An authenticated NRT session's STC_send_outputs in RUNNING after a step: the master lost the
        outputs, which are sent again (our extension; DCP 1.0 allows the request in COMPUTED only)."""
        return self.auth is not None and self.op_mode == OpMode.NRT and self.state == State.RUNNING and \
            m.type == PduType.STC_send_outputs and self.ticks > 0

    def _fail(self, exc):
        """A failure of the served unit: ERROR_HANDLING, the unit terminated, ERROR_RESOLVED."""
        self.log(f"dcp slave: the unit failed: {exc}")
        self.error = Error.PROTOCOL_ERROR_GENERIC
        self.clock = None
        self._notify(State.ERROR_HANDLING)
        self._drop_unit()
        self._notify(State.ERROR_RESOLVED)

    # -- checks -------------------------------------------------------------------------------------

    def _check_register(self, m):
        if m.uuid != _uuid_bytes(self.desc.uuid):
            return Error.INVALID_UUID
        if m.op_mode not in self.desc.op_modes:
            return Error.INVALID_OP_MODE
        if m.major != P.DCP_MAJOR:
            return Error.INVALID_MAJOR_VERSION
        if m.minor != P.DCP_MINOR:
            return Error.INVALID_MINOR_VERSION
        return Error.NONE

    def _variable(self, vr, causality):
        v = self.variables.get(vr)
        return v if v is not None and v.causality == causality else None

    def _check(self, m):
        t, cfg = m.type, self.cfg
        if t == PduType.STC_prepare:
            return self._check_complete()
        if t == PduType.STC_run and self.op_mode != OpMode.NRT and 0 < m.start_time < wallclock.time() - 1:
            return Error.INVALID_START_TIME
        if t == PduType.STC_do_step:
            _, _, low, high = self.desc.nrt_steps
            return Error.NONE if low <= m.steps <= high else Error.INVALID_STEPS
        if t == PduType.CFG_time_res:
            ok = m.denominator > 0 and m.numerator > 0 and self.desc.supports_resolution(m.numerator, m.denominator)
            return Error.NONE if ok else Error.INVALID_TIME_RESOLUTION
        if t == PduType.CFG_steps:
            _, _, low, high = self.desc.output_steps
            return Error.NONE if low <= m.steps <= high else Error.INVALID_STEPS
        if t in (PduType.CFG_input, PduType.CFG_tunable_parameter):
            v = self._variable(m.vr, "input" if t == PduType.CFG_input else "parameter")
            if v is None:
                return Error.INVALID_VALUE_REFERENCE
            return Error.NONE if cast_allowed(v.data_type, m.data_type) else Error.INVALID_SOURCE_DATA_TYPE
        if t == PduType.CFG_output:
            return Error.NONE if self._variable(m.vr, "output") else Error.INVALID_VALUE_REFERENCE
        if t == PduType.CFG_parameter:
            v = self._variable(m.vr, "parameter")
            if v is None:
                return Error.INVALID_VALUE_REFERENCE
            if not cast_allowed(v.data_type, m.data_type):
                return Error.INVALID_SOURCE_DATA_TYPE
            try:
                P.PayloadCodec([m.data_type]).unpack(m.payload)
            except PduError:
                return Error.INVALID_LENGTH
            return Error.NONE
        if t in (PduType.CFG_source_network_information, PduType.CFG_target_network_information,
                 PduType.CFG_param_network_information):
            if m.protocol != P.TransportProtocol.UDP_IPv4:
                return Error.INVALID_TRANSPORT_PROTOCOL
            if t != PduType.CFG_target_network_information and m.port not in (0, self.port) and m.port < 1024:
                return Error.INVALID_NETWORK_INFORMATION
            return Error.NONE
        if t == PduType.CFG_scope and m.data_id in cfg.tunables:
            return Error.INVALID_SCOPE
        return Error.NONE

    def _check_complete(self):
        """STC_prepare: the configuration is complete (AbstractDcpManagerSlave::checkForError)."""
        cfg = self.cfg
        for table, error in ((cfg.inputs, Error.INCOMPLETE_CONFIG_GAP_INPUT_POS),
                             (cfg.outputs, Error.INCOMPLETE_CONFIG_GAP_OUTPUT_POS),
                             (cfg.tunables, Error.INCOMPLETE_CONFIG_GAP_TUNABLE_POS)):
            if any(sorted(positions) != list(range(len(positions))) for positions in table.values()):
                return error
        if any(d not in cfg.sources for d in cfg.inputs):
            return Error.INCOMPLETE_CONFIG_NW_INFO_INPUT
        if any(d not in cfg.targets for d in cfg.outputs):
            return Error.INCOMPLETE_CONFIG_NW_INFO_OUTPUT
        if any(d not in cfg.param_sources for d in cfg.tunables):
            return Error.INCOMPLETE_CONFIG_NW_INFO_TUNABLE
        if any(d not in cfg.steps for d in cfg.outputs):
            return Error.INCOMPLETE_CONFIG_STEPS
        if self._resolution() is None:
            return Error.INCOMPLETE_CONFIG_TIME_RESOLUTION
        if any(d not in cfg.scopes for d in list(cfg.inputs) + list(cfg.outputs)):
            return Error.INCOMPLETE_CONFIG_SCOPE
        return Error.NONE

    def _resolution(self):
        """(numerator, denominator): CFG_time_res's, else the description's fixed or recommended one."""
        if self.cfg.time_res is not None:
            return self.cfg.time_res
        for numerator, denominator, fixed, recommended in self.desc.resolutions:
            if fixed or recommended:
                return numerator, denominator
        return None

    # -- actions ------------------------------------------------------------------------------------

    def _act(self, m):
        t, cfg = m.type, self.cfg
        if t == PduType.CFG_time_res:
            cfg.time_res = (m.numerator, m.denominator)
        elif t == PduType.CFG_steps:
            cfg.steps[m.data_id] = m.steps
        elif t == PduType.CFG_input:
            cfg.inputs.setdefault(m.data_id, {})[m.pos] = (m.vr, m.data_type)
        elif t == PduType.CFG_output:
            cfg.outputs.setdefault(m.data_id, {})[m.pos] = m.vr
        elif t == PduType.CFG_tunable_parameter:
            cfg.tunables.setdefault(m.data_id, {})[m.pos] = (m.vr, m.data_type)
        elif t == PduType.CFG_scope:
            cfg.scopes[m.data_id] = m.scope
        elif t == PduType.CFG_source_network_information:
            cfg.sources[m.data_id] = (P.ip_from_wire(m.ip), m.port)
        elif t == PduType.CFG_target_network_information:
            cfg.targets[m.data_id] = (P.ip_from_wire(m.ip), m.port)
        elif t == PduType.CFG_param_network_information:
            cfg.param_sources[m.data_id] = (P.ip_from_wire(m.ip), m.port)
        elif t == PduType.CFG_parameter:
            cfg.parameters.append((m.vr, m.data_type, m.payload))
        elif t == PduType.CFG_clear:
            self.cfg = _Session()
            self.last_seq = self.seq_at_register
        elif t == PduType.STC_prepare:
            self._notify(State.PREPARING)
            self._open_data_sockets()
            self._notify(State.PREPARED)
        elif t == PduType.STC_configure:
            self._notify(State.CONFIGURING)
            self._configure()
            self._notify(State.CONFIGURED)
        elif t == PduType.STC_initialize:
            self._notify(State.INITIALIZING)
            if not self.in_init:
                self.unit.enter_initialization()
                self.in_init = True
            self._notify(State.INITIALIZED)
        elif t == PduType.STC_run:
            self._run(m)
        elif t == PduType.STC_do_step:
            if self.auth is not None and not self._inputs_fresh():
                self.pending_step = m            # acknowledged; it runs when the inputs are in
            else:
                self._do_step(m)
        elif t == PduType.STC_send_outputs:
            if self.state == State.INITIALIZED:
                self._notify(State.SENDING_I)
                self._send_outputs(P.Scope.INITIALIZATION)
                self._notify(State.CONFIGURED)
            else:
                self._notify(State.SENDING_D)
                self._send_outputs(P.Scope.RUN_NON_REAL_TIME)
                self._notify(self.run_last_exit)
        elif t == PduType.STC_stop:
            self.clock = None
            self._notify(State.STOPPING)
            self._drop_unit()
            self._notify(State.STOPPED)
        elif t == PduType.STC_reset:
            self.error = Error.NONE
            self._drop_unit()
            self._notify(State.CONFIGURATION)
        elif t == PduType.STC_deregister:
            self._notify(State.ALIVE)
            self.log("dcp slave: deregistered" + (f"; {describe_auth(self.counters.auth)}" if self.auth else ""))
            self._deregister()

    def _open_data_sockets(self):
        """A UDP socket for every input port other than the control port (opened at STC_prepare)."""
        ports = {port for _, port in list(self.cfg.sources.values()) + list(self.cfg.param_sources.values())}
        for port in ports - {0, self.port}:
            sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            try:
                sock.bind((self.host, port))
            except OSError as exc:
                sock.close()
                raise CosimError(f"cannot open the data port {port}: {exc.strerror}") from None
            self.selector.register(sock, selectors.EVENT_READ)
            self._data_socks[port] = sock

    def _configure(self):
        """CONFIGURING: a new unit, set up at time 0, with the CFG_parameter values."""
        self.unit = self.make_unit()
        self.unit.setup(0.0, None)
        for vr, data_type, payload in self.cfg.parameters:
            v = self.variables[vr]
            (value,) = P.PayloadCodec([data_type]).unpack(payload)
            self.unit.set_values([vr], [_fmi_value(v, value)], v.fmi_type)
        self.codecs = {d: P.PayloadCodec([t for _, (_, t) in sorted(pos.items())])
                       for d, pos in list(self.cfg.inputs.items())}
        self.param_codecs = {d: P.PayloadCodec([t for _, (_, t) in sorted(pos.items())])
                             for d, pos in self.cfg.tunables.items()}
        self.out_vrs = {d: [vr for _, vr in sorted(pos.items())] for d, pos in self.cfg.outputs.items()}
        self.out_codecs = {d: P.PayloadCodec([self.variables[vr].data_type for vr in vrs])
                           for d, vrs in self.out_vrs.items()}
        self.readers = {d: self._reader(vrs) for d, vrs in self.out_vrs.items()}

    def _reader(self, vrs):
        """A call reading the values of `vrs` (outputs) from the unit, by FMI type."""
        groups = {}
        for i, vr in enumerate(vrs):
            groups.setdefault(self.variables[vr].fmi_type, []).append((i, vr))
        getters = [(self.unit.getter(fmi_type), items) for fmi_type, items in groups.items()]

        def read():
            values = [None] * len(vrs)
            for get, items in getters:
                for (i, _), value in zip(items, get([vr for _, vr in items])):
                    values[i] = value
            return values
        return read

    def _run(self, m):
        if self.state == State.CONFIGURED:
            self._notify(State.SYNCHRONIZING)
            if not self.in_init:
                self.unit.enter_initialization()
                self.in_init = True
            self.unit.exit_initialization()
            self.exited_init = True
            if self.op_mode == OpMode.NRT:           # outputs only after STC_send_outputs (DCP 1.0)
                self._notify(State.SYNCHRONIZED)
            else:
                numerator, denominator = self._resolution()
                steps = min(self.cfg.steps.values(), default=1)
                self.period_steps = steps
                self.period = steps * numerator / denominator
                start = wallclock.monotonic()
                if m.start_time > 0:
                    start += max(0.0, m.start_time - wallclock.time())
                self.clock = [start, start]        # next tick, origin
                self.clock_ticks = 0
                self.last_heard = wallclock.monotonic()
        else:
            self.used_inputs = self._newest_inputs()
            self._notify(State.RUNNING)

    def _newest_inputs(self):
        """{input data_id: the sequence id of its newest DAT applied, or None}."""
        return {d: self.data_seq_in.get((False, d)) for d in self.cfg.inputs}

    def _inputs_fresh(self):
        """Whether every input data_id has a DAT newer than the one the last step used (an authenticated
        NRT master sends all of them before each STC_do_step)."""
        return all(seq not in (None, self.used_inputs.get(d)) for d, seq in self._newest_inputs().items())

    def _do_step(self, m):
        self.run_last_exit = self.state
        self._notify(State.COMPUTING)
        numerator, denominator = self._resolution()
        self.unit.do_step(self.ticks * numerator / denominator, m.steps * numerator / denominator)
        self.ticks += m.steps
        self.used_inputs = self._newest_inputs()
        self._notify(State.COMPUTED)

    def _real_time_step(self, now):
        """One SRT period: step the model (in RUNNING and after the watchdog), send the outputs."""
        next_tick, origin = self.clock
        if self.state in (State.RUNNING, State.ERROR_HANDLING, State.ERROR_RESOLVED):
            numerator, denominator = self._resolution()
            try:
                self.unit.do_step(self.ticks * numerator / denominator, self.period)
            except CosimError as exc:
                return self._fail(exc)
            self.ticks += self.period_steps
        self._send_outputs(P.Scope.RUN_NON_REAL_TIME)
        if self.state == State.SYNCHRONIZING:
            self._notify(State.SYNCHRONIZED)
        self.clock_ticks += 1
        next_tick = origin + self.clock_ticks * self.period
        if now - next_tick > self.period:                   # a whole period late: count, realign
            self.counters.late_steps += 1
            self.clock_ticks = int((now - origin) / self.period) + 1
            next_tick = origin + self.clock_ticks * self.period
        if self.clock is not None:
            self.clock[0] = next_tick

    def _send_outputs(self, scope):
        for data_id, read in self.readers.items():
            if self.cfg.scopes.get(data_id, P.Scope.INITIALIZATION_RUN_NON_REAL_TIME) not in \
                    (scope, P.Scope.INITIALIZATION_RUN_NON_REAL_TIME) or data_id not in self.cfg.targets:
                continue
            seq = self.data_seq_out.get(data_id, 0)
            self.data_seq_out[data_id] = (seq + 1) & 0xFFFF
            payload = self.out_codecs[data_id].pack(read())
            self._send(P.make(PduType.DAT_input_output, payload, seq=seq, data_id=data_id),
                       self.cfg.targets[data_id])

    # -- data ---------------------------------------------------------------------------------------

    def _data(self, m, sender):
        parameter = m.type == PduType.DAT_parameter
        table = self.cfg.tunables if parameter else self.cfg.inputs
        if m.data_id not in table or m.type not in ALLOWED[self.state]:
            self.counters.dropped += 1
            return
        key = (parameter, m.data_id)
        last = self.data_seq_in.get(key)
        ahead = None if last is None else (m.seq - last) & 0xFFFF
        if ahead is not None and (ahead == 0 or ahead >= 0x8000):
            self.counters.stale_data += 1       # a copy or an older one the network delayed: never applied
            return
        if ahead is not None and ahead > 1:
            self.counters.data_gaps += 1
        codecs = getattr(self, "param_codecs" if parameter else "codecs", {})
        try:
            values = codecs[m.data_id].unpack(m.payload)
        except (KeyError, PduError) as exc:
            self.counters.malformed += 1
            self.throttled(("data", m.data_id), sender, f"dcp slave: data PDU {m.data_id} dropped: {exc}")
            return
        if self.state in (State.ERROR_HANDLING, State.ERROR_RESOLVED):
            self.counters.dropped += 1          # the safe state holds until STC_reset or STC_deregister
            return
        self.data_seq_in[key] = m.seq
        self.last_heard = wallclock.monotonic()
        if self.unit is None:
            return
        positions = sorted(table[m.data_id].items())
        try:
            self._write([vr for _, (vr, _) in positions], values)
            if self.pending_step is not None and self._inputs_fresh():
                step, self.pending_step = self.pending_step, None
                self._do_step(step)
        except CosimError as exc:
            self._fail(exc)

    def _write(self, vrs, values):
        groups = {}
        for vr, value in zip(vrs, values):
            v = self.variables[vr]
            groups.setdefault(v.fmi_type, ([], []))
            groups[v.fmi_type][0].append(vr)
            groups[v.fmi_type][1].append(_fmi_value(v, value))
        for fmi_type, (group_vrs, group_values) in groups.items():
            self.unit.set_values(group_vrs, group_values, fmi_type)

    # -- watchdog -----------------------------------------------------------------------------------

    def _watchdog_fired(self, now):
        silent = now - self.last_heard
        if self.state in _REAL_TIME_STATES:
            self.counters.watchdog += 1
            safe = {vr: value for vr, value in self.safe_values.items() if value is not None}
            names = ", ".join(f"{self.variables[vr].name} = {value:g}" if isinstance(value, float) else
                              f"{self.variables[vr].name} = {value}" for vr, value in safe.items())
            self.log(f"dcp slave: WATCHDOG: no PDU from the master for {silent:.3f} s; inputs set to their "
                     f"safe values ({names})")
            if self.unit is not None and safe:
                self._write(list(safe), list(safe.values()))
            self.safe_since = now
            self.error = Error.PROTOCOL_ERROR_HEARTBEAT_MISSED
            self._notify(State.ERROR_HANDLING)
            self._notify(State.ERROR_RESOLVED)
            self.last_heard = now
        elif self.state == State.ERROR_RESOLVED and self.safe_since is not None:
            self.log(f"dcp slave: still no master after {now - self.safe_since:.3f} s in the safe state; "
                     "deregistering (ALIVE) for a new master")
            self._notify(State.ALIVE)
            self._deregister()


def _uuid_bytes(text):
    return uuidlib.UUID(text).bytes


def _fmi_value(variable, value):
    """A DCP value as its FMI type wants it (Booleans travel as uint8)."""
    if variable.fmi_type == "Boolean":
        return bool(value)
    if variable.fmi_type == "Real":
        return float(value)
    return value
