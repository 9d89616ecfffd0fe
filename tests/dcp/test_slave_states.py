"""The slave's state machine against raw PDUs: the documented order is accepted, anything else NACKed
with the error code DCPLib's slave gives (AbstractDcpManagerSlave::checkForError)."""
import socket
import uuid

import pytest

from cosim.dcp import dcpx
from cosim.dcp import pdu as P
from cosim.dcp.auth import TO_SLAVE, Authenticator
from cosim.dcp.pdu import DataType, Error, OpMode, PduType, State

KEY = b"0123456789abcdef0123456789abcdef"


class Client:
    """A hand-written master: one socket, our own sequence ids."""

    def __init__(self, port, key=None):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(2.0)
        self.address = ("127.0.0.1", port)
        self.seq = 100
        self.auth = None if key is None else Authenticator(key, TO_SLAVE)

    def send_raw(self, raw):
        self.sock.sendto(self.auth.seal(raw) if self.auth else raw, self.address)

    def send(self, pdu_type, payload=b"", **fields):
        fields.setdefault("seq", self.seq)
        fields.setdefault("receiver", 1)
        self.seq = fields["seq"] + 1
        self.send_raw(P.encode(P.make(pdu_type, payload, **fields)))
        return fields["seq"]

    def recv(self):
        data, _ = self.sock.recvfrom(65535)
        if self.auth:
            data = self.auth.open(data, self.address)
        return P.decode(data)

    def expect(self, pdu_type, **fields):
        message = self.recv()
        assert message.type == pdu_type, str(message)
        for key, value in fields.items():
            assert message.fields[key] == value, str(message)
        return message

    def nothing(self, timeout=0.2):
        self.sock.settimeout(timeout)
        try:
            with pytest.raises(TimeoutError):
                self.recv()
        finally:
            self.sock.settimeout(2.0)


def register(client, desc, op_mode=OpMode.NRT):
    seq = client.send(PduType.STC_register, state=State.ALIVE, uuid=uuid.UUID(desc.uuid).bytes, op_mode=op_mode,
                      major=1, minor=0)
    client.expect(PduType.RSP_ack, seq=seq, sender=1)
    client.expect(PduType.NTF_state_changed, state=State.CONFIGURATION)


def test_documented_order_is_accepted(serve):
    served = serve()
    desc = dcpx.read(served.dcpx)
    client = Client(served.port)
    register(client, desc)
    byname = desc.by_name()
    n_ref, tau = byname["n_ref_1"], byname["tau_X"]
    mine = client.sock.getsockname()
    for pdu_type, fields in [
            (PduType.CFG_time_res, dict(numerator=1, denominator=1000)),
            (PduType.CFG_input, dict(data_id=1, pos=0, vr=n_ref.vr, data_type=DataType.float64)),
            (PduType.CFG_scope, dict(data_id=1, scope=0)),
            (PduType.CFG_source_network_information, dict(data_id=1, protocol=0, port=served.port,
                                                          ip=P.ip_to_wire("127.0.0.1"))),
            (PduType.CFG_steps, dict(steps=10, data_id=2)),
            (PduType.CFG_output, dict(data_id=2, pos=0, vr=tau.vr)),
            (PduType.CFG_scope, dict(data_id=2, scope=0)),
            (PduType.CFG_target_network_information, dict(data_id=2, protocol=0, port=mine[1],
                                                          ip=P.ip_to_wire(mine[0])))]:
        client.expect(PduType.RSP_ack, seq=client.send(pdu_type, **fields))
    for pdu_type, state, states in [(PduType.STC_prepare, State.CONFIGURATION, [State.PREPARING, State.PREPARED]),
                                    (PduType.STC_configure, State.PREPARED, [State.CONFIGURING, State.CONFIGURED])]:
        client.expect(PduType.RSP_ack, seq=client.send(pdu_type, state=state))
        for s in states:
            client.expect(PduType.NTF_state_changed, state=s)
    client.send_raw(P.encode(P.make(PduType.DAT_input_output, P.PayloadCodec([DataType.float64]).pack([1000.0]),
                                    seq=0, data_id=1)))
    client.expect(PduType.RSP_ack, seq=client.send(PduType.STC_initialize, state=State.CONFIGURED))
    client.expect(PduType.NTF_state_changed, state=State.INITIALIZING)
    client.expect(PduType.NTF_state_changed, state=State.INITIALIZED)
    client.nothing()                                                    # no output before it is asked for
    client.expect(PduType.RSP_ack, seq=client.send(PduType.STC_send_outputs, state=State.INITIALIZED))
    client.expect(PduType.NTF_state_changed, state=State.SENDING_I)
    client.expect(PduType.DAT_input_output, data_id=2, seq=0)
    client.expect(PduType.NTF_state_changed, state=State.CONFIGURED)
    client.expect(PduType.RSP_ack, seq=client.send(PduType.STC_run, state=State.CONFIGURED, start_time=0))
    client.expect(PduType.NTF_state_changed, state=State.SYNCHRONIZING)
    client.expect(PduType.NTF_state_changed, state=State.SYNCHRONIZED)  # no data PDU in between (DCP 1.0)
    client.nothing()
    client.expect(PduType.RSP_ack, seq=client.send(PduType.STC_run, state=State.SYNCHRONIZED, start_time=0))
    client.expect(PduType.NTF_state_changed, state=State.RUNNING)
    client.expect(PduType.RSP_ack, seq=client.send(PduType.STC_do_step, state=State.RUNNING, steps=10))
    client.expect(PduType.NTF_state_changed, state=State.COMPUTING)
    client.expect(PduType.NTF_state_changed, state=State.COMPUTED)
    client.expect(PduType.RSP_ack, seq=client.send(PduType.STC_send_outputs, state=State.COMPUTED))
    client.expect(PduType.NTF_state_changed, state=State.SENDING_D)
    data = client.expect(PduType.DAT_input_output, data_id=2, seq=1)
    assert P.PayloadCodec([DataType.float64]).unpack(data.payload)[0] > 0       # thrust from 1000 rpm
    client.expect(PduType.NTF_state_changed, state=State.RUNNING)
    client.expect(PduType.RSP_ack, seq=client.send(PduType.STC_stop, state=State.RUNNING))
    client.expect(PduType.NTF_state_changed, state=State.STOPPING)
    client.expect(PduType.NTF_state_changed, state=State.STOPPED)
    client.expect(PduType.RSP_ack, seq=client.send(PduType.STC_deregister, state=State.STOPPED))
    client.expect(PduType.NTF_state_changed, state=State.ALIVE)


def test_wrong_pdus_are_nacked_with_the_right_code(serve):
    served = serve()
    desc = dcpx.read(served.dcpx)
    client = Client(served.port)
    bad = client.send(PduType.STC_register, state=State.ALIVE, uuid=uuid.uuid4().bytes, op_mode=OpMode.NRT,
                      major=1, minor=0)
    client.expect(PduType.RSP_nack, seq=bad, error=Error.INVALID_UUID, exp_seq=bad + 1)
    bad = client.send(PduType.STC_register, state=State.RUNNING, uuid=uuid.UUID(desc.uuid).bytes,
                      op_mode=OpMode.NRT, major=1, minor=0)
    client.expect(PduType.RSP_nack, seq=bad, error=Error.INVALID_STATE_ID)
    bad = client.send(PduType.STC_register, state=State.ALIVE, uuid=uuid.UUID(desc.uuid).bytes,
                      op_mode=OpMode.HRT, major=1, minor=0)
    client.expect(PduType.RSP_nack, seq=bad, error=Error.INVALID_OP_MODE)
    register(client, desc)
    seq = client.send(PduType.STC_configure, state=State.PREPARED)            # not allowed in CONFIGURATION
    client.expect(PduType.RSP_nack, seq=seq, error=Error.PROTOCOL_ERROR_PDU_NOT_ALLOWED_IN_THIS_STATE,
                  exp_seq=seq + 1)
    seq = client.send(PduType.STC_prepare, state=State.RUNNING)               # wrong state_id
    client.expect(PduType.RSP_nack, seq=seq, error=Error.INVALID_STATE_ID)
    seq = client.send(PduType.CFG_time_res, seq=client.seq + 5, numerator=1, denominator=1000)
    client.expect(PduType.RSP_nack, seq=seq, error=Error.INVALID_SEQUENCE_ID, exp_seq=seq - 5)
    client.seq = seq - 5                                                       # a NACKed id is not consumed
    seq = client.send(PduType.CFG_time_res, numerator=1, denominator=3)
    client.expect(PduType.RSP_nack, seq=seq, error=Error.INVALID_TIME_RESOLUTION)
    seq = client.send(PduType.CFG_output, data_id=2, pos=0, vr=desc.by_name()["n_ref_1"].vr)
    client.expect(PduType.RSP_nack, seq=seq, error=Error.INVALID_VALUE_REFERENCE)
    seq = client.send(PduType.STC_prepare, state=State.CONFIGURATION)        # nothing configured: fine
    client.expect(PduType.RSP_ack, seq=seq)
    client.expect(PduType.NTF_state_changed, state=State.PREPARING)
    client.expect(PduType.NTF_state_changed, state=State.PREPARED)
    raw = P.encode(P.make(PduType.STC_configure, seq=client.seq, receiver=1, state=State.PREPARED))
    client.send_raw(raw + b"\x00")                                            # one byte too many
    client.expect(PduType.RSP_nack, seq=client.seq, error=Error.INVALID_LENGTH)
    client.seq += 1
    seq = client.send(PduType.STC_do_step, state=State.PREPARED, steps=1)
    client.expect(PduType.RSP_nack, seq=seq, error=Error.PROTOCOL_ERROR_PDU_NOT_ALLOWED_IN_THIS_STATE)
    client.send(PduType.INF_state, receiver=9)                                # another receiver: dropped
    client.nothing()
    seq = client.send(PduType.INF_state, seq=client.seq - 1)
    client.expect(PduType.RSP_state_ack, seq=seq, state=State.PREPARED)
    assert served.slave.counters.malformed == 1


def test_unauthenticated_or_corrupt_pdus_are_rejected_and_counted(serve):
    served = serve(key=KEY)
    desc = dcpx.read(served.dcpx)
    plain = Client(served.port)
    plain.send(PduType.INF_state)                                              # no tag
    plain.nothing()
    keyed = Client(served.port, key=KEY)
    register(keyed, desc)
    raw = keyed.auth.seal(P.encode(P.make(PduType.INF_state, seq=keyed.seq, receiver=1)))
    keyed.sock.sendto(raw[:6] + bytes([raw[6] ^ 1]) + raw[7:], keyed.address)     # one bit flipped
    keyed.nothing()
    wrong = Client(served.port, key=b"another key of at least 16 bytes")
    wrong.send(PduType.INF_state)
    wrong.nothing()
    keyed.sock.sendto(raw, keyed.address)                                     # the genuine one: answered
    keyed.expect(PduType.RSP_state_ack, state=State.CONFIGURATION)
    keyed.sock.sendto(raw, keyed.address)                                     # replayed: ignored
    keyed.nothing()
    assert served.slave.counters.rejected == {"missing": 1, "bad": 2, "duplicate": 1, "stale": 0}
    assert served.slave.state == State.CONFIGURATION
