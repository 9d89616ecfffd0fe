"""DCP 1.0 PDUs: the constants and the encoding of every PDU a master and a slave exchange.

Facts from the DCP standard 1.0 (section 5, "Protocol Data Units") as DCPLib defines them
(modelica/DCPLib, include/core/dcp/model/constant/*.hpp and model/pdu/*.hpp) and as
../shared/spec/DCP.md measured them: everything little-endian, one PDU per UDP datagram, no length
prefix on the wire (DCPLib's 4-byte length indicator is internal to its buffers).

    request   type u8, pdu_seq_id u16, receiver u8, fields...      (STC_*, CFG_*, INF_*)
    response  type u8, resp_seq_id u16, sender u8, fields...       (RSP_*)
    notify    type u8, sender u8, fields...                         (NTF_state_changed)
    data      type u8, pdu_seq_id u16, data_id u16, payload         (DAT_input_output, DAT_parameter)

`encode(Pdu)` gives the bytes, `decode(bytes)` the `Pdu`; a datagram that is not a well-formed PDU
raises `PduError` carrying the DCP error code a slave answers with (INVALID_LENGTH for a known type of
the wrong size, DcpPduFactory's isSizeCorrect; NOT_SUPPORTED_PDU for an unknown type).
"""
import ipaddress
import struct
from dataclasses import dataclass, field
from enum import IntEnum


class PduType(IntEnum):
    """DcpPduType.hpp."""
    STC_register = 0x01
    STC_deregister = 0x02
    STC_prepare = 0x03
    STC_configure = 0x04
    STC_initialize = 0x05
    STC_run = 0x06
    STC_do_step = 0x07
    STC_send_outputs = 0x08
    STC_stop = 0x09
    STC_reset = 0x0A
    CFG_time_res = 0x20
    CFG_steps = 0x21
    CFG_input = 0x22
    CFG_output = 0x23
    CFG_clear = 0x24
    CFG_target_network_information = 0x25
    CFG_source_network_information = 0x26
    CFG_parameter = 0x27
    CFG_tunable_parameter = 0x28
    CFG_param_network_information = 0x29
    CFG_logging = 0x2A
    CFG_scope = 0x2B
    INF_state = 0x80
    INF_error = 0x81
    INF_log = 0x82
    RSP_ack = 0xB0
    RSP_nack = 0xB1
    RSP_state_ack = 0xB2
    RSP_error_ack = 0xB3
    RSP_log_ack = 0xB4
    NTF_state_changed = 0xE0
    NTF_log = 0xE1
    DAT_input_output = 0xF0
    DAT_parameter = 0xF1


class State(IntEnum):
    """DcpState.hpp: the slave's state machine (standard section 4)."""
    ALIVE = 0x00
    CONFIGURATION = 0x01
    PREPARING = 0x02
    PREPARED = 0x03
    CONFIGURING = 0x04
    CONFIGURED = 0x05
    INITIALIZING = 0x06
    INITIALIZED = 0x07
    SENDING_I = 0x08
    SYNCHRONIZING = 0x09
    SYNCHRONIZED = 0x0A
    RUNNING = 0x0B
    COMPUTING = 0x0C
    COMPUTED = 0x0D
    SENDING_D = 0x0E
    STOPPING = 0x0F
    STOPPED = 0x10
    ERROR_HANDLING = 0x11
    ERROR_RESOLVED = 0x12


class OpMode(IntEnum):
    """DcpOpMode.hpp."""
    HRT = 0
    SRT = 1
    NRT = 2


class Error(IntEnum):
    """DcpError.hpp (error codes of RSP_nack and RSP_error_ack). NOT_SUPPORTED_TRANSPORT_PROTOCOL is
    0x4004 as the standard lists it (DCPLib's header writes the octal literal 04004)."""
    NONE = 0x0000
    PROTOCOL_ERROR_GENERIC = 0x1001
    PROTOCOL_ERROR_HEARTBEAT_MISSED = 0x1002
    PROTOCOL_ERROR_PDU_NOT_ALLOWED_IN_THIS_STATE = 0x1003
    PROTOCOL_ERROR_PROPERTY_VIOLATED = 0x1004
    PROTOCOL_ERROR_STATE_TRANSITION_IN_PROGRESS = 0x1005
    INVALID_LENGTH = 0x2001
    INVALID_LOG_CATEGORY = 0x2002
    INVALID_LOG_LEVEL = 0x2003
    INVALID_LOG_MODE = 0x2004
    INVALID_MAJOR_VERSION = 0x2005
    INVALID_MINOR_VERSION = 0x2006
    INVALID_NETWORK_INFORMATION = 0x2007
    INVALID_OP_MODE = 0x2008
    INVALID_PAYLOAD = 0x2009
    INVALID_SCOPE = 0x200A
    INVALID_SOURCE_DATA_TYPE = 0x200B
    INVALID_START_TIME = 0x200C
    INVALID_STATE_ID = 0x200D
    INVALID_STEPS = 0x200E
    INVALID_TIME_RESOLUTION = 0x200F
    INVALID_TRANSPORT_PROTOCOL = 0x2010
    INVALID_UUID = 0x2011
    INVALID_VALUE_REFERENCE = 0x2012
    INVALID_SEQUENCE_ID = 0x2013
    INCOMPLETE_CONFIG_GAP_INPUT_POS = 0x3001
    INCOMPLETE_CONFIG_GAP_OUTPUT_POS = 0x3002
    INCOMPLETE_CONFIG_GAP_TUNABLE_POS = 0x3003
    INCOMPLETE_CONFIG_NW_INFO_INPUT = 0x3004
    INCOMPLETE_CONFIG_NW_INFO_OUTPUT = 0x3005
    INCOMPLETE_CONFIG_NW_INFO_TUNABLE = 0x3006
    INCOMPLETE_CONFIG_SCOPE = 0x3007
    INCOMPLETE_CONFIG_STEPS = 0x3008
    INCOMPLETE_CONFIG_TIME_RESOLUTION = 0x3009
    INCOMPLETE_CONFIGURATION = 0x300A
    NOT_SUPPORTED_LOG_ON_NOTIFICATION = 0x4001
    NOT_SUPPORTED_LOG_ON_REQUEST = 0x4002
    NOT_SUPPORTED_VARIABLE_STEPS = 0x4003
    NOT_SUPPORTED_TRANSPORT_PROTOCOL = 0x4004
    NOT_SUPPORTED_PDU = 0x4005
    NOT_SUPPORTED_PDU_SIZE = 0x4006


class DataType(IntEnum):
    """DcpDataType.hpp: the wire types of variables (strings and binaries: u32 length, then bytes)."""
    uint8 = 0
    uint16 = 1
    uint32 = 2
    uint64 = 3
    int8 = 4
    int16 = 5
    int32 = 6
    int64 = 7
    float32 = 8
    float64 = 9
    string = 10
    binary = 11


class Scope(IntEnum):
    """DcpScope.hpp: in which superstates a data_id's configuration is valid (CFG_scope)."""
    INITIALIZATION_RUN_NON_REAL_TIME = 0
    INITIALIZATION = 1
    RUN_NON_REAL_TIME = 2


class TransportProtocol(IntEnum):
    """DcpTransportProtocol.hpp (only UDP/IPv4 is served here)."""
    UDP_IPv4 = 0


DCP_MAJOR, DCP_MINOR = 1, 0
MAX_PDU = 1020       # DCPLib receives into 1024 bytes with a 4-byte offset (DCP.md)
MAX_PAYLOAD = 900    # DCPLib's slave builds an output DAT in a 900-byte payload buffer, unchecked: 112 Float64

# struct layout of each fixed PDU after its type byte, and its field names
_STC = ("<HBB", ("seq", "receiver", "state"))
_LAYOUTS = {
    PduType.STC_register: ("<HBB16sBBB", ("seq", "receiver", "state", "uuid", "op_mode", "major", "minor")),
    PduType.STC_deregister: _STC, PduType.STC_prepare: _STC, PduType.STC_configure: _STC,
    PduType.STC_initialize: _STC, PduType.STC_send_outputs: _STC, PduType.STC_stop: _STC,
    PduType.STC_reset: _STC,
    PduType.STC_run: ("<HBBq", ("seq", "receiver", "state", "start_time")),
    PduType.STC_do_step: ("<HBBI", ("seq", "receiver", "state", "steps")),
    PduType.CFG_time_res: ("<HBII", ("seq", "receiver", "numerator", "denominator")),
    PduType.CFG_steps: ("<HBIH", ("seq", "receiver", "steps", "data_id")),
    PduType.CFG_input: ("<HBHHQB", ("seq", "receiver", "data_id", "pos", "vr", "data_type")),
    PduType.CFG_output: ("<HBHHQ", ("seq", "receiver", "data_id", "pos", "vr")),
    PduType.CFG_clear: ("<HB", ("seq", "receiver")),
    PduType.CFG_target_network_information: ("<HBHBHI", ("seq", "receiver", "data_id", "protocol", "port", "ip")),
    PduType.CFG_source_network_information: ("<HBHBHI", ("seq", "receiver", "data_id", "protocol", "port", "ip")),
    PduType.CFG_tunable_parameter: ("<HBHHQB", ("seq", "receiver", "data_id", "pos", "vr", "data_type")),
    PduType.CFG_param_network_information: ("<HBHBHI", ("seq", "receiver", "data_id", "protocol", "port", "ip")),
    PduType.CFG_scope: ("<HBHB", ("seq", "receiver", "data_id", "scope")),
    PduType.INF_state: ("<HB", ("seq", "receiver")),
    PduType.INF_error: ("<HB", ("seq", "receiver")),
    PduType.RSP_ack: ("<HB", ("seq", "sender")),
    PduType.RSP_nack: ("<HBHH", ("seq", "sender", "exp_seq", "error")),
    PduType.RSP_state_ack: ("<HBB", ("seq", "sender", "state")),
    PduType.RSP_error_ack: ("<HBH", ("seq", "sender", "error")),
    PduType.NTF_state_changed: ("<BB", ("sender", "state")),
}
# PDUs with a fixed head and a variable payload (DAT_*: data_id; CFG_parameter: vr and data type)
_VARIABLE = {
    PduType.DAT_input_output: ("<HH", ("seq", "data_id")),
    PduType.DAT_parameter: ("<HH", ("seq", "data_id")),
    PduType.CFG_parameter: ("<HBQB", ("seq", "receiver", "vr", "data_type")),
}
# PDUs of the logging family, which this implementation does not support: only their head is read
_HEAD_ONLY = {PduType.CFG_logging, PduType.INF_log}
_STRUCTS = {t: (struct.Struct(fmt), names) for t, (fmt, names) in {**_LAYOUTS, **_VARIABLE}.items()}
_ENUMS = {"state": State, "op_mode": OpMode, "error": Error, "data_type": DataType, "scope": Scope}


class PduError(ValueError):
    """A datagram that is not a well-formed DCP PDU; `error` is the DCP error code for the NACK,
    `type` the PDU type if known, `head` its (seq, receiver) if readable."""

    def __init__(self, message, error, type=None, head=None):
        super().__init__(message)
        self.error = error
        self.type = type
        self.head = head


@dataclass
class Pdu:
    """One PDU: its type and fields (names as in the layouts above), `payload` for DAT and
    CFG_parameter."""
    type: PduType
    fields: dict = field(default_factory=dict)
    payload: bytes = b""

    def __getattr__(self, name):
        try:
            return self.__dict__["fields"][name]
        except KeyError:
            raise AttributeError(name) from None

    def __str__(self):
        items = ", ".join(f"{k}={v.name if isinstance(v, IntEnum) else v}" for k, v in self.fields.items())
        more = f", payload={len(self.payload)} bytes" if self.payload else ""
        return f"{self.type.name}({items}{more})"


def size(pdu_type):
    """The length in bytes of a fixed-size PDU type (None for the variable ones)."""
    entry = _STRUCTS.get(pdu_type)
    return None if entry is None or pdu_type in _VARIABLE else 1 + entry[0].size


def make(pdu_type, payload=b"", **fields):
    return Pdu(PduType(pdu_type), fields, payload)


def encode(pdu):
    """The bytes of `pdu` (every field of its layout must be given)."""
    layout, names = _STRUCTS[pdu.type]
    try:
        values = [int(pdu.fields[n]) if n != "uuid" else pdu.fields[n] for n in names]
        return bytes((pdu.type,)) + layout.pack(*values) + pdu.payload
    except KeyError as exc:
        raise ValueError(f"{pdu.type.name}: field {exc.args[0]!r} is missing") from None
    except struct.error as exc:
        raise ValueError(f"{pdu.type.name}: {exc}") from None


def decode(data):
    """The Pdu in `data`, or PduError (NOT_SUPPORTED_PDU: unknown type; INVALID_LENGTH: wrong size)."""
    if not data:
        raise PduError("empty datagram", Error.INVALID_LENGTH)
    try:
        pdu_type = PduType(data[0])
    except ValueError:
        raise PduError(f"unknown PDU type 0x{data[0]:02x}", Error.NOT_SUPPORTED_PDU) from None
    head = _head(pdu_type, data)
    if pdu_type in _HEAD_ONLY:
        if head is None:
            raise PduError(f"{pdu_type.name} of {len(data)} bytes is too short", Error.INVALID_LENGTH, pdu_type)
        return Pdu(pdu_type, {"seq": head[0], "receiver": head[1]}, bytes(data[4:]))
    if pdu_type not in _STRUCTS:          # a DCP type this implementation neither sends nor reads (NTF_log)
        raise PduError(f"{pdu_type.name} is not a PDU this implementation handles", Error.NOT_SUPPORTED_PDU,
                       pdu_type, head)
    layout, names = _STRUCTS[pdu_type]
    body = data[1:]
    if pdu_type in _VARIABLE:
        if len(body) < layout.size:
            raise PduError(f"{pdu_type.name} of {len(data)} bytes is shorter than its {1 + layout.size}-byte head",
                           Error.INVALID_LENGTH, pdu_type, head)
        values, payload = layout.unpack_from(body), bytes(body[layout.size:])
    else:
        if len(body) != layout.size:
            raise PduError(f"{pdu_type.name} must be {1 + layout.size} bytes, got {len(data)}",
                           Error.INVALID_LENGTH, pdu_type, head)
        values, payload = layout.unpack(body), b""
    fields = {}
    for name, value in zip(names, values):
        kind = _ENUMS.get(name)
        if kind is not None:
            try:
                value = kind(value)
            except ValueError:
                if pdu_type in (PduType.RSP_nack, PduType.RSP_error_ack):
                    pass            # an error code we do not know is still reported as its number
                else:
                    raise PduError(f"{pdu_type.name}: {value} is not a valid {name}",
                                   _INVALID_FIELD.get(name, Error.INVALID_PAYLOAD), pdu_type, head) from None
        fields[name] = value
    return Pdu(pdu_type, fields, payload)


_INVALID_FIELD = {"state": Error.INVALID_STATE_ID, "op_mode": Error.INVALID_OP_MODE, "scope": Error.INVALID_SCOPE,
                  "data_type": Error.INVALID_SOURCE_DATA_TYPE}


def _head(pdu_type, data):
    """(seq, receiver) of a request, if the datagram is long enough to hold them."""
    if pdu_type < PduType.RSP_ack and len(data) >= 4:
        return struct.unpack_from("<HB", data, 1)
    return None


def ip_to_wire(host):
    """An IPv4 address as DCP's u32 (the numeric address, packed little-endian: 127.0.0.1 ->
    bytes 01 00 00 7f)."""
    return int(ipaddress.IPv4Address(host))


def ip_from_wire(value):
    return str(ipaddress.IPv4Address(value))


# -- payloads -----------------------------------------------------------------------------------------

_FIXED = {DataType.uint8: "B", DataType.uint16: "H", DataType.uint32: "I", DataType.uint64: "Q",
          DataType.int8: "b", DataType.int16: "h", DataType.int32: "i", DataType.int64: "q",
          DataType.float32: "f", DataType.float64: "d"}


def type_size(data_type):
    """Bytes of one value of a fixed-size data type; None for string and binary."""
    code = _FIXED.get(data_type)
    return None if code is None else struct.calcsize("<" + code)


class PayloadCodec:
    """Packs and unpacks the values of one data_id (positions 0..n-1 in order, standard section 5.6)."""

    def __init__(self, data_types):
        self.data_types = [DataType(t) for t in data_types]
        fixed = all(t in _FIXED for t in self.data_types)
        self._struct = struct.Struct("<" + "".join(_FIXED[t] for t in self.data_types)) if fixed else None

    @property
    def fixed_size(self):
        return None if self._struct is None else self._struct.size

    def pack(self, values):
        if self._struct is not None:
            return self._struct.pack(*values)
        parts = []
        for data_type, value in zip(self.data_types, values):
            if data_type in _FIXED:
                parts.append(struct.pack("<" + _FIXED[data_type], value))
            else:
                raw = value.encode("utf-8") if data_type == DataType.string else bytes(value)
                parts.append(struct.pack("<I", len(raw)) + raw)
        return b"".join(parts)

    def unpack(self, payload):
        """The values of `payload`, or PduError(INVALID_LENGTH) if it does not hold exactly them."""
        if self._struct is not None:
            if len(payload) != self._struct.size:
                raise PduError(f"payload of {len(payload)} bytes, expected {self._struct.size}",
                               Error.INVALID_LENGTH)
            return list(self._struct.unpack(payload))
        values, offset = [], 0
        try:
            for data_type in self.data_types:
                if data_type in _FIXED:
                    code = "<" + _FIXED[data_type]
                    values.append(struct.unpack_from(code, payload, offset)[0])
                    offset += struct.calcsize(code)
                else:
                    (length,) = struct.unpack_from("<I", payload, offset)
                    raw = payload[offset + 4:offset + 4 + length]
                    if len(raw) != length:
                        raise struct.error("string runs past the payload")
                    values.append(raw.decode("utf-8", "replace") if data_type == DataType.string else bytes(raw))
                    offset += 4 + length
        except struct.error:
            raise PduError("payload shorter than its configured values", Error.INVALID_LENGTH) from None
        if offset != len(payload):
            raise PduError(f"payload of {len(payload)} bytes, expected {offset}", Error.INVALID_LENGTH)
        return values
