"""Fuzzing the DCP stack (issue 17): the decoder, a live served slave and the master's receive path take
any bytes without raising out of their loops or changing state, and a normal NRT session afterwards gives
the local results to the byte."""
import random
import socket
import struct
import time

from hypothesis import given, settings
from hypothesis import strategies as st

from cosim.dcp import pdu as P
from cosim.dcp.master import DcpUnit
from cosim.dcp.pdu import PduError, PduType, State
from cosim.dcp.slave import DcpSlave
from cosim.runner import run_system
from cosim.scenario import load
from cosim.system import build_system

from test_dcp_run import ROOT, dcp_variant

TYPES = [t.value for t in PduType]


@settings(max_examples=3000, deadline=None)
@given(st.binary(max_size=1100))
def test_the_decoder_takes_any_bytes(data):
    try:
        P.decode(data)
    except PduError:
        pass                                 # the one way it refuses


@settings(max_examples=4000, deadline=None)
@given(st.sampled_from(TYPES), st.binary(max_size=64))
def test_the_decoder_takes_every_type_with_any_body(pdu_type, body):
    try:
        message = P.decode(bytes([pdu_type]) + body)
    except PduError as exc:
        assert exc.error is not None
    else:
        assert message.type == pdu_type
        if message.type not in P._HEAD_ONLY:            # those it reads by their head only (logging)
            assert P.decode(P.encode(message)) == message   # what it reads, it writes back the same


def datagrams(rng, n):
    """n hostile datagrams: random bytes; every PDU type with a random body; PDUs of each type at their own
    length with random fields (enumerations out of range too), addressed to slave 1 with nearby sequence
    ids; truncations and extensions of those."""
    out = []
    for k in range(n):
        kind = k % 4
        t = rng.choice(TYPES)
        if kind == 0:
            out.append(rng.randbytes(rng.randrange(0, 1100)))
        elif kind == 1:
            out.append(bytes([t]) + rng.randbytes(rng.randrange(0, 40)))
        else:
            head = struct.pack("<BHB", t, rng.randrange(0, 8), 1)      # type, seq near 0, receiver 1
            valid = head + rng.randbytes(rng.randrange(0, 30))
            if kind == 3:
                valid = valid[:rng.randrange(1, len(valid) + 1)] + rng.randbytes(rng.randrange(0, 3))
            out.append(valid)
    return out


def settle(counters, quiet=0.005, limit=0.5):
    """Wait until the slave has received nothing new for `quiet` s (at most `limit` s)."""
    end, last, since = time.monotonic() + limit, counters.received, time.monotonic()
    while time.monotonic() < end:
        time.sleep(0.001)
        if counters.received != last:
            last, since = counters.received, time.monotonic()
        elif time.monotonic() - since >= quiet:
            return


def test_a_served_slave_survives_a_flood_and_then_serves_a_session_to_the_byte(serve, tmp_path):
    """30 000 hostile datagrams from three senders at a served thruster bank (at least 20 000 of them
    reach it: the rest a full socket buffer drops, as a flood does): it answers or drops each, stays ALIVE
    (none registers it), logs a bounded number of lines; then a normal NRT session gives the local CSV to
    the byte."""
    served = serve()
    rng = random.Random(17)
    senders = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(3)]
    for sock in senders:
        sock.bind(("127.0.0.1", 0))
        sock.setblocking(False)
    target = ("127.0.0.1", served.port)
    sent = 0
    for i, data in enumerate(datagrams(rng, 30_000)):
        try:
            senders[i % 3].sendto(data, target)
            sent += 1
        except (BlockingIOError, OSError):
            pass
        if i % 100 == 99:                    # a flood, paced so that the slave handles most of it
            settle(served.slave.counters)    # rather than the kernel dropping it from a full buffer
    settle(served.slave.counters)
    for sock in senders:
        sock.close()
    counters = served.slave.counters
    assert served.thread.is_alive()
    assert counters.received >= 20_000 and counters.internal == 0, (sent, counters.as_dict())
    assert served.slave.state == State.ALIVE and served.slave.master is None
    assert len(served.lines) < 500, len(served.lines)        # throttled: not a line per datagram

    local = run_system(build_system(load(ROOT / "scenarios" / "thrust_observer.yaml"), mode="in-process"),
                       tmp_path / "local.csv")
    remote = run_system(build_system(load(dcp_variant(served, tmp_path)), mode="in-process"), tmp_path / "dcp.csv")
    assert local.complete and remote.complete, (local.error, remote.error)
    assert (tmp_path / "local.csv").read_bytes() == (tmp_path / "dcp.csv").read_bytes()


def test_the_masters_receive_path_takes_any_bytes(serve, tmp_path):
    """What the master's socket receives (from the slave's address) is used, counted or dropped: 20 000
    hostile datagrams leave no internal error and no value changed but by a well-formed output PDU."""
    served = serve()
    unit = DcpUnit("thrusters", served.dcpx, 0.01, host="127.0.0.1", port=served.port)
    try:
        before, received = dict(unit.values), unit.count["pdus_received"]
        rng = random.Random(18)
        for data in datagrams(rng, 20_000):
            unit._receive(data)
        assert unit.count["internal"] == 0, unit.count
        assert unit.count["pdus_received"] - received == 20_000
        changed = {vr for vr, value in unit.values.items() if value != before[vr]}
        assert not changed or unit.count["outputs_received"] > 0
    finally:
        unit.terminate()


TRUSTED = {PduType.RSP_ack, PduType.RSP_nack, PduType.RSP_state_ack, PduType.RSP_error_ack,
           PduType.NTF_state_changed}


class HostileSlave(DcpSlave):
    """A served bank that, besides its proper answers, sends the master garbage from its own address:
    before it handles each STC_do_step, random bytes, unexpected types, truncations and well-formed
    output PDUs of every data_id with random values and sequence ids (nobody asked for them: counted
    and dropped); before each STC_send_outputs, when the master awaits outputs, the same but no
    well-formed output (a well-formed output then is the answer, as DCP 1.0 has it). Answers and state
    notifications are left out: a master takes those from its slave's address by design (DCP 1.0
    authenticates nothing; the key of docs/hil.md does)."""
    rng = random.Random(19)
    sent = 0

    def handle(self, data, sender):
        asked = data[:1] == bytes([PduType.STC_send_outputs])
        if asked or data[:1] == bytes([PduType.STC_do_step]):
            for garbage in datagrams(self.rng, 12):
                if garbage and garbage[0] in TRUSTED:
                    continue
                self.sock.sendto(garbage, sender)
                self.sent += 1
            for data_id, values in self.out_vrs.items():
                count = self.rng.choice((1, 2, 112)) if asked else len(values)   # wrong lengths when asked
                payload = self.rng.randbytes(8 * count)
                self.sock.sendto(P.encode(P.make(PduType.DAT_input_output, payload, seq=self.rng.randrange(65536),
                                                 data_id=data_id)), sender)
                self.sent += 1
        super().handle(data, sender)


def test_a_master_against_a_hostile_slave_runs_the_session_to_the_byte(serve, tmp_path):
    """Some 40 000 garbage datagrams on the master's socket during a 2000-step NRT run: no internal
    error, each counted (malformed, dropped, unsolicited), and the run gives the local CSV to the byte."""
    served = serve(slave_class=HostileSlave)
    local = run_system(build_system(load(ROOT / "scenarios" / "thrust_observer.yaml"), mode="in-process"),
                       tmp_path / "local.csv")
    system = build_system(load(dcp_variant(served, tmp_path)), mode="in-process")
    remote = run_system(system, tmp_path / "dcp.csv")
    assert local.complete and remote.complete, (local.error, remote.error)
    counts = system.units["thrusters"].counters()
    assert served.slave.sent > 30_000 and counts["internal"] == 0, counts
    assert counts["unsolicited"] >= 2000 and counts["malformed"] + counts["dropped"] > 20_000, counts
    assert (tmp_path / "local.csv").read_bytes() == (tmp_path / "dcp.csv").read_bytes()
