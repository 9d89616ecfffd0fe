"""PDU layouts and lengths as ../shared/spec/DCP.md and DCPLib's headers give them."""
import uuid

import pytest

from cosim.dcp import pdu as P
from cosim.dcp.pdu import DataType, Error, OpMode, PduError, PduType, State

UUID = uuid.UUID("bcb912fe-5e59-11ec-bf63-0242ac130002")

EXAMPLES = [
    (PduType.STC_register, 24, dict(seq=7, receiver=1, state=State.ALIVE, uuid=UUID.bytes, op_mode=OpMode.NRT,
                                     major=1, minor=0)),
    (PduType.STC_prepare, 5, dict(seq=8, receiver=1, state=State.CONFIGURATION)),
    (PduType.STC_run, 13, dict(seq=9, receiver=1, state=State.CONFIGURED, start_time=0)),
    (PduType.STC_do_step, 9, dict(seq=10, receiver=1, state=State.RUNNING, steps=10)),
    (PduType.CFG_time_res, 12, dict(seq=11, receiver=1, numerator=1, denominator=1000)),
    (PduType.CFG_steps, 10, dict(seq=12, receiver=1, steps=10, data_id=3)),
    (PduType.CFG_input, 17, dict(seq=13, receiver=1, data_id=1, pos=2, vr=42, data_type=DataType.float64)),
    (PduType.CFG_output, 16, dict(seq=14, receiver=1, data_id=2, pos=0, vr=43)),
    (PduType.CFG_scope, 7, dict(seq=15, receiver=1, data_id=2, scope=P.Scope.INITIALIZATION_RUN_NON_REAL_TIME)),
    (PduType.CFG_source_network_information, 13, dict(seq=16, receiver=1, data_id=1, protocol=0, port=5555,
                                                        ip=P.ip_to_wire("127.0.0.1"))),
    (PduType.INF_state, 4, dict(seq=17, receiver=1)),
    (PduType.RSP_ack, 4, dict(seq=17, sender=1)),
    (PduType.RSP_nack, 8, dict(seq=17, sender=1, exp_seq=18, error=Error.INVALID_STATE_ID)),
    (PduType.RSP_state_ack, 5, dict(seq=17, sender=1, state=State.RUNNING)),
    (PduType.RSP_error_ack, 6, dict(seq=17, sender=1, error=Error.NONE)),
    (PduType.NTF_state_changed, 3, dict(sender=1, state=State.COMPUTED)),
]


@pytest.mark.parametrize("pdu_type,length,fields", EXAMPLES, ids=[e[0].name for e in EXAMPLES])
def test_round_trip_and_length(pdu_type, length, fields):
    raw = P.encode(P.make(pdu_type, **fields))
    assert len(raw) == length == P.size(pdu_type)
    assert raw[0] == pdu_type
    decoded = P.decode(raw)
    assert decoded.type == pdu_type and decoded.fields == fields


def test_register_bytes_and_ip_order():
    raw = P.encode(P.make(PduType.STC_register, **EXAMPLES[0][2]))
    assert raw[:5] == bytes([0x01, 7, 0, 1, State.ALIVE])          # type, seq u16 LE, receiver, state
    assert raw[5:21] == UUID.bytes and raw[21:] == bytes([OpMode.NRT, 1, 0])
    info = P.encode(P.make(PduType.CFG_target_network_information, seq=1, receiver=1, data_id=2, protocol=0,
                           port=0x1234, ip=P.ip_to_wire("127.0.0.1")))
    assert info[-6:] == bytes([0x34, 0x12, 0x01, 0x00, 0x00, 0x7F])
    assert P.ip_from_wire(P.decode(info).ip) == "127.0.0.1"
    steps = P.encode(P.make(PduType.CFG_steps, seq=1, receiver=1, steps=10, data_id=3))
    assert steps[4:] == bytes([10, 0, 0, 0, 3, 0])                  # steps before data_id


def test_data_pdu_payload():
    codec = P.PayloadCodec([DataType.float64, DataType.int32, DataType.string, DataType.uint8])
    values = [1.0 / 3.0, -5, "héllo", 1]
    raw = P.encode(P.make(PduType.DAT_input_output, codec.pack(values), seq=65535, data_id=4))
    assert raw[:5] == bytes([0xF0, 0xFF, 0xFF, 4, 0])
    message = P.decode(raw)
    assert codec.unpack(message.payload) == values
    with pytest.raises(PduError) as info:
        P.PayloadCodec([DataType.float64] * 2).unpack(message.payload[:12])
    assert info.value.error == Error.INVALID_LENGTH


def test_malformed_pdus_are_clear_errors():
    raw = P.encode(P.make(PduType.STC_do_step, seq=3, receiver=1, state=State.RUNNING, steps=1))
    with pytest.raises(PduError, match="STC_do_step must be 9 bytes, got 8") as info:
        P.decode(raw[:-1])
    assert info.value.error == Error.INVALID_LENGTH and info.value.head == (3, 1)
    with pytest.raises(PduError, match="unknown PDU type 0x55") as info:
        P.decode(b"\x55\x00\x00\x01")
    assert info.value.error == Error.NOT_SUPPORTED_PDU
    with pytest.raises(PduError) as info:
        P.decode(P.encode(P.make(PduType.STC_prepare, seq=1, receiver=1, state=0))[:-1] + b"\x77")
    assert info.value.error == Error.INVALID_STATE_ID
    with pytest.raises(PduError, match="empty"):
        P.decode(b"")
