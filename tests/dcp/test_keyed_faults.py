"""Authenticated DCP links through a real network's faults (issue 32): the fault proxy relays a keyed
session without rewriting what is signed (`relay_port`, the master's `reply_to`); the receivers'
anti-replay windows refuse every duplicate and accept a late fresh datagram once; an authenticated NRT
session is byte for byte the local run under duplication, loss, reordering and jitter; SRT completes
with its statistics; a datagram captured and replayed later is refused; a keyless or wrong-key master
is refused within the registration's timeout."""
import socket
import time

import pytest

from cosim.dcp.auth import TO_MASTER, TO_SLAVE, WINDOW, AuthError, Authenticator, ReplayWindow
from cosim.dcp.proxy import UdpProxy
from cosim.errors import CosimError
from cosim.runner import run_system
from cosim.scenario import load
from cosim.system import build_system

from conftest import ROOT

KEY = "0123456789abcdef0123456789abcdef"
FAULTS = {"duplicate": 0.3, "loss": 0.2, "reorder": 0.1, "jitter": 0.05}


def shortened(path, stop):
    """The scenario at `path` stopped at `stop` s, without its later events."""
    lines = path.read_text().replace("stop: 20.0", f"stop: {stop}").split("\n")
    kept = "\n".join(line for line in lines if not line.startswith("  - {at: ")
                      or float(line.split("at: ")[1].split(",")[0]) < stop)
    return kept.replace("events:\noutput:", "events: []\noutput:")


def keyed_scenario(tmp_path, served, proxy, stop, mode="nrt"):
    text = shortened(ROOT / "scenarios" / "thrust_observer_dcp.yaml", stop)
    relay = f"{proxy.relay_address[0]}:{proxy.relay_address[1]}"
    text = (text.replace("dcp: ../build/thrusters.dcpx", f"dcp: {served.dcpx}")
            .replace("port: 5555", f"port: {proxy.address[1]}\n    reply_to: '{relay}'\n    key: '{KEY}'")
            .replace("mode: nrt", f"mode: {mode}"))
    if mode == "srt":        # in real time; outputs up to 100 ms late (jitter both ways) and lost: held
        text = text.replace("hold_steps: 2", "hold_steps: 50") + "real_time: {paced: true}\n"   # as `run` paces it
    path = tmp_path / f"keyed_{mode}.yaml"
    path.write_text(text)
    return path


def local_run(tmp_path, stop):
    local = tmp_path / "local.yaml"
    local.write_text(shortened(ROOT / "scenarios" / "thrust_observer.yaml", stop))
    result = run_system(build_system(load(local), mode="in-process"), tmp_path / "local.csv")
    assert result.complete, result.error
    return tmp_path / "local.csv"


def test_the_window_accepts_each_counter_once_late_ones_too_and_refuses_what_is_below_it():
    window = ReplayWindow(8)
    verdicts = [window.admit(c) for c in (10, 12, 11, 11, 12, 3, 13, 20, 13, 12, 21, 50, 43, 42)]
    assert verdicts == ["fresh", "fresh", "late", "duplicate", "duplicate", "stale", "fresh", "fresh",
                        "duplicate", "stale", "fresh", "fresh", "late", "stale"]
    assert WINDOW >= 64


def test_a_sealed_stream_reordered_and_duplicated_is_opened_once_per_datagram_and_counted():
    master, slave = Authenticator(KEY.encode(), TO_SLAVE), Authenticator(KEY.encode(), TO_MASTER)
    sealed = [master.seal(bytes([k]) * 8) for k in range(100)]
    arrivals = sealed[:40] + [sealed[41], sealed[40]] + sealed[42:] + sealed[10:20] + [sealed[99]]
    opened = []
    for datagram in arrivals:
        try:
            opened.append(slave.open(datagram, ("127.0.0.1", 1)))
        except AuthError as exc:
            assert exc.reason == "duplicate"
    assert sorted(opened) == sorted(bytes([k]) * 8 for k in range(100))            # each one exactly once
    assert slave.counts == {"accepted": 100, "late": 1, "missing": 0, "bad": 0, "duplicate": 11, "stale": 0}
    later = [master.seal(b"x" * 8) for _ in range(WINDOW + 1)]
    for datagram in later:
        slave.open(datagram, ("127.0.0.1", 1))
    with pytest.raises(AuthError, match="below the newest accepted") as err:   # the window has moved on
        slave.open(later[0], ("127.0.0.1", 2))                                      # even from another port
    assert err.value.reason == "stale"


@pytest.mark.slow
def test_a_keyed_nrt_session_through_duplication_loss_reordering_and_jitter_is_the_local_run(serve, tmp_path):
    """0.4 s of the thrust observer's run (40 steps; each takes a few round trips of up to 100 ms and
    the recoveries of what is lost: scripts/keyed_faults.py runs longer ones and more seeds)."""
    served = serve(key=KEY.encode())
    local = local_run(tmp_path, 0.4)
    with UdpProxy(("127.0.0.1", served.port), relay_port=0, seed=2, **FAULTS) as proxy:
        system = build_system(load(keyed_scenario(tmp_path, served, proxy, 0.4)), mode="in-process")
        result = run_system(system, tmp_path / "keyed.csv")
    assert result.complete, result.error
    assert (tmp_path / "keyed.csv").read_bytes() == local.read_bytes()
    time.sleep(0.2)                             # what was in flight when the run ended
    master, slave, counts = system.units["thrusters"].counters(), served.slave.counters.auth, proxy.counts
    assert counts["to_slave"]["rewritten"] == 0                       # nothing signed was touched
    for injected in counts.values():
        assert injected["lost"] > 0 and injected["duplicated"] > 0 and injected["reordered"] > 0
    # to the slave, which is still listening: every copy the proxy added refused as a duplicate and never
    # decoded, every other datagram sent on accepted once, the reordered ones among them late
    to_slave = counts["to_slave"]
    assert slave["duplicate"] == to_slave["duplicated"] and slave["stale"] == slave["bad"] == 0
    assert slave["accepted"] + slave["duplicate"] == to_slave["sent"]
    assert 0 < slave["late"] <= to_slave["reordered"]
    # to the master, whose socket closes with the run: the same, but for the last answers in flight then
    to_master, auth = counts["to_master"], master["auth"]
    assert auth["stale"] == auth["bad"] == 0 and 0 < auth["late"] <= to_master["reordered"]
    assert to_master["sent"] - 4 <= auth["accepted"] + auth["duplicate"] <= to_master["sent"]
    assert to_master["duplicated"] - 4 <= auth["duplicate"] <= to_master["duplicated"]
    assert master["resent"] > 0


@pytest.mark.slow
def test_a_keyed_srt_session_through_the_faults_completes_with_its_statistics(serve, tmp_path):
    """The slave's watchdog (0.5 s by default) must outlast a few of the master's 0.2 s resends on a link
    that loses one datagram in five: 2 s here."""
    served = serve(key=KEY.encode(), watchdog=2.0)
    with UdpProxy(("127.0.0.1", served.port), relay_port=0, seed=3, **FAULTS) as proxy:
        system = build_system(load(keyed_scenario(tmp_path, served, proxy, 1.0, mode="srt")), mode="in-process")
        result = run_system(system, tmp_path / "srt.csv", real_time=True)
    assert result.complete, result.error
    master = system.units["thrusters"].counters()
    assert master["steps"] == 100 and master["outputs_received"] > 50
    assert master["lost"] > 0 and master["arrival_interval_s"]["median"] > 0
    time.sleep(0.2)                             # what was in flight when the run ended
    counts = proxy.counts
    # the slave's outputs keep coming until STC_stop: those after the master closed never arrive
    assert 0 < master["auth"]["duplicate"] <= counts["to_master"]["duplicated"]
    assert master["auth"]["stale"] == master["auth"]["bad"] == 0
    assert served.slave.counters.auth["duplicate"] == counts["to_slave"]["duplicated"]


def test_a_datagram_captured_and_replayed_a_second_later_is_refused_and_never_decoded(serve, tmp_path):
    served = serve(key=KEY.encode())
    local_run(tmp_path, 0.5)
    captured = []

    class Tap(UdpProxy):
        def _admit(self, direction, flow, data):
            if direction == "to_slave":
                captured.append(data)
            super()._admit(direction, flow, data)

    with Tap(("127.0.0.1", served.port), relay_port=0) as proxy:
        system = build_system(load(keyed_scenario(tmp_path, served, proxy, 0.5)), mode="in-process")
        result = run_system(system, tmp_path / "keyed.csv")
    assert result.complete, result.error
    time.sleep(1.0)
    before = dict(served.slave.counters.auth)
    handled = served.slave.counters.received
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as attacker:    # from an address of its own
        for datagram in captured[-50:] + captured[:50]:
            attacker.sendto(datagram, ("127.0.0.1", served.port))
    deadline = time.monotonic() + 5.0
    while served.slave.counters.received < handled + 100 and time.monotonic() < deadline:
        time.sleep(0.01)
    after = served.slave.counters.auth
    assert after["accepted"] == before["accepted"]                      # none of the 100 decoded
    assert after["duplicate"] + after["stale"] - before["duplicate"] - before["stale"] == 100
    assert served.slave.state.name == "ALIVE"                           # deregistered, and stays so


@pytest.mark.parametrize("key, what", [(None, "ignores unauthenticated PDUs"),
                                       ("another key of at least 16 bytes", "with the same shared key")])
def test_a_keyless_or_wrong_key_master_is_refused_within_the_registration_timeout(serve, tmp_path, key, what):
    served = serve(key=KEY.encode())
    text = shortened(ROOT / "scenarios" / "thrust_observer_dcp.yaml", 0.5).replace(
        "dcp: ../build/thrusters.dcpx", f"dcp: {served.dcpx}").replace("port: 5555", f"port: {served.port}" + (
            f"\n    key: '{key}'" if key else ""))
    path = tmp_path / "intruder.yaml"
    path.write_text(text)
    started = time.monotonic()
    with pytest.raises(CosimError, match="no DCP slave answers") as err:
        build_system(load(path), mode="in-process")
    assert time.monotonic() - started < 3.0 and what in str(err.value)
    reason = "missing" if key is None else "bad"
    assert served.slave.counters.auth[reason] >= 3 and served.slave.counters.auth["accepted"] == 0
