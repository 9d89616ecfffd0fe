"""A UDP fault-injection proxy between a DCP master and a slave (or any two UDP peers), for tests and
for checking how a link and a co-simulation take delay, loss, duplication and reordering.

The master sends to the proxy's listening address instead of the slave's; the proxy forwards every
datagram to the slave from a socket of its own per master address (as a NAT does: the slave's replies
to that socket go back to that master address), and back. Per direction and datagram, seeded draws
decide: lost (`loss`), delayed by `delay` + uniform(0, `jitter`) s, sent twice (`duplicate`), or held
back until the next datagram of its flow has been sent, then sent after it (`reorder`; at most
`hold` s, after which it goes on alone and is not counted as reordered). Jitter never reorders: a
flow's datagrams leave in the order they came, so that all reordering is the counted one. With
`burst` (s), what is due leaves only at the multiples of `burst` (a lagging link that catches up in
bursts, as DCPLib's SRT loop did on a loaded machine: docs/hil.md).

Between DCP peers the slave's data must take the proxy too. Two ways:

- `dcp`: the proxy rewrites the network information the master configures (plain PDUs only: an
  authenticated PDU cannot be rewritten without breaking its tag);
- `relay_port` (for authenticated sessions, and any other): the proxy rewrites nothing. It reaches the
  slave from one socket on `relay_port` (0: a free one, see `relay_address`), and the master is told
  that address as where the slave answers it: the DCP unit's `reply_to: HOST:PORT` (the CFG_target_
  network_information it sends). The slave's answers, notifications and outputs then all come to the
  relay socket and go on to the master, each way through the faults, and every byte the two ends sign
  arrives as they signed it. The proxy holds no key.

`counts` says exactly what happened per direction ("to_slave", "to_master"): received, lost,
duplicated (copies added), reordered, sent (datagrams out, copies included), rewritten (DCP network
information). When the proxy stops, what is still in flight is sent at once, so that
received = lost + sent - duplicated.

    with UdpProxy(("127.0.0.1", 40000), loss=0.01, seed=1, dcp=True) as proxy:   # the slave's port
        ...  # the master talks to proxy.address
    print(proxy.counts)

    python -m cosim.dcp.proxy --listen 40001 --to 127.0.0.1:40000 --dcp --loss 0.01 --delay-ms 2 --jitter-ms 1
"""
import argparse
import ipaddress
import math
import random
import selectors
import signal
import socket
import struct
import sys
import threading
import time
from collections import deque

DIRECTIONS = ("to_slave", "to_master")
COUNTERS = ("received", "lost", "duplicated", "reordered", "sent", "rewritten")
MAX_DATAGRAM = 65535
# DCP 1.0 CFG_target/source/param_network_information (../shared/spec/DCP.md): type, seq, receiver,
# data_id, protocol, port, IPv4 address as a little-endian u32 of the numeric address
NETWORK_INFO = struct.Struct("<BHBHBHI")
CFG_TARGET_NETWORK_INFORMATION = 0x25
NETWORK_INFO_TYPES = (CFG_TARGET_NETWORK_INFORMATION, 0x26, 0x29)


class _Flow:
    """The datagrams of one way between a master address and the slave: `queue` of (release time,
    data, copies, hold) in flight, and the one `held` back for reordering, (data, copies, latest
    release)."""

    def __init__(self, sock, destination, counts, hold):
        self.sock = sock
        self.destination = destination
        self.counts = counts
        self.hold = hold
        self.queue = deque()
        self.held = None
        self.last_release = 0.0

    def next_due(self):
        due = [self.queue[0][0]] if self.queue else []
        return min(due + ([self.held[2]] if self.held else []), default=None)

    def release(self, now, flush=False):
        """Send what is due at `now` (everything if `flush`)."""
        while self.queue and (flush or self.queue[0][0] <= now):
            _, data, copies, hold = self.queue.popleft()
            if hold and not flush and self.held is None:
                self.held = (data, copies, now + self.hold)
                continue
            self._send(data, copies)
            if self.held is not None:
                self._send(*self.held[:2])
                self.counts["reordered"] += 1
                self.held = None
        if self.held is not None and (flush or now >= self.held[2]):
            self._send(*self.held[:2])
            self.held = None

    def _send(self, data, copies):
        for _ in range(copies):
            try:
                self.sock.sendto(data, self.destination)
            except OSError:            # e.g. nobody listens on a loopback port: the datagram is gone
                pass
            self.counts["sent"] += 1
        self.counts["duplicated"] += copies - 1


class UdpProxy:
    """Forwards between masters sending to `listen` and the slave at `target` ((host, port) each;
    port 0 listens on a free port, see `address`), injecting the faults given. A context manager: the
    proxy runs in a thread from enter to exit. Times in s, the others probabilities in [0, 1].

    dcp: rewrite the network information a DCP master configures (plain CFG_*_network_information
    PDUs) so that the slave's data goes through the proxy too: its inputs arrive where the proxy sends
    them (the slave's control port) and its outputs go to a socket of the proxy, which sends them on,
    from the listening address, to where the master asked for them. Authenticated PDUs cannot be
    rewritten and pass unchanged.
    """

    def __init__(self, target, listen=("127.0.0.1", 0), delay=0.0, jitter=0.0, loss=0.0, duplicate=0.0,
                 reorder=0.0, hold=0.05, seed=0, dcp=False, burst=0.0, relay_port=None):
        for name, value in (("loss", loss), ("duplicate", duplicate), ("reorder", reorder)):
            if not (isinstance(value, (int, float)) and 0 <= value <= 1):
                raise ValueError(f"{name} is a probability in [0, 1], not {value!r}")
        for name, value in (("delay", delay), ("jitter", jitter), ("hold", hold), ("burst", burst)):
            if not (isinstance(value, (int, float)) and 0 <= value <= 60):
                raise ValueError(f"{name} is a time in [0, 60] s, not {value!r}")
        try:
            self.target = (socket.gethostbyname(target[0]), int(target[1]))
        except (socket.gaierror, UnicodeError):
            raise ValueError(f"unknown host {target[0]!r}") from None
        self.listen = listen
        self.delay, self.jitter, self.hold, self.burst = delay, jitter, hold, burst
        self.loss, self.duplicate, self.reorder = loss, duplicate, reorder
        if dcp and relay_port is not None:
            raise ValueError("give dcp (rewrite the network information) or relay_port (announce where the "
                             "slave answers), not both")
        self.dcp = dcp
        self.relay_port = relay_port
        self.relay_address = None
        self._random = {d: random.Random(f"{seed}/{d}") for d in DIRECTIONS}
        self._counts = {d: dict.fromkeys(COUNTERS, 0) for d in DIRECTIONS}
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = self._failure = None
        self.address = None

    @property
    def counts(self):
        """{direction: {counter: n}}: what the proxy did so far."""
        with self._lock:
            return {d: dict(c) for d, c in self._counts.items()}

    def __enter__(self):
        self._front = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self._front.bind(self.listen)
        except OSError as exc:
            self._front.close()
            raise OSError(f"cannot listen on {self.listen[0]}:{self.listen[1]}: {exc.strerror}") from None
        self._front.setblocking(False)
        self.address = self._front.getsockname()
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
            probe.connect(self.target)
            self._local_ip = probe.getsockname()[0]      # the address the slave can answer
        self._selector = selectors.DefaultSelector()
        self._selector.register(self._front, selectors.EVENT_READ, None)
        self._sockets = []
        self._flows = []
        self._to_slave = {}         # master address -> its flow to the slave (from its own socket)
        self._returns = {}          # where a master wants the slave's outputs -> the proxy's socket for them
        self._relay = None          # relay_port: the one socket towards the slave and its way back
        if self.relay_port is not None:
            try:
                sock, back = self._socket(None, self.relay_port)
            except OSError as exc:
                self._close_sockets()
                raise OSError(f"cannot relay from port {self.relay_port}: {exc.strerror}") from None
            self._relay = (sock, back)
            self.relay_address = sock.getsockname()
        self._stop.clear()
        self._thread = threading.Thread(target=self._serve, name="udp-proxy", daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self._close_sockets()
        if self._failure is not None:
            raise RuntimeError("the proxy's thread failed") from self._failure

    def _close_sockets(self):
        for sock in self._sockets + [self._front]:
            sock.close()
        self._selector.close()

    def _serve(self):
        try:
            while not self._stop.is_set():
                due = [t for t in (f.next_due() for f in self._flows) if t is not None]
                wait = min([0.05] + [max(0.0, t - time.perf_counter()) for t in due])
                for key, _ in self._selector.select(wait):
                    self._receive(key.fileobj, key.data)
                now = time.perf_counter()
                with self._lock:
                    for flow in self._flows:
                        flow.release(now)
            with self._lock:
                for flow in self._flows:
                    flow.release(0.0, flush=True)
        except Exception as exc:    # reported by __exit__
            self._failure = exc

    def _socket(self, to_master, port=0):
        """A socket of the proxy towards the slave, on `port`, and its flow back: what arrives on it goes
        to `to_master` (an address; None until a master is heard from)."""
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            sock.bind((self._local_ip, port))
        except OSError:
            sock.close()
            raise
        sock.setblocking(False)
        back = _Flow(self._front, to_master, self._counts["to_master"], self.hold)
        self._selector.register(sock, selectors.EVENT_READ, back)
        self._sockets.append(sock)
        self._flows.append(back)
        return sock, back

    def _receive(self, sock, back):
        """Take every datagram waiting on `sock`: from a master on the front socket (`back` None), else
        from the slave, for the flow `back`."""
        while True:
            try:
                data, sender = sock.recvfrom(MAX_DATAGRAM)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:          # an ICMP error of an earlier send: not a datagram
                continue
            if back is not None:
                if back.destination is not None:
                    self._admit("to_master", back, data)
                continue
            if self._relay is not None:       # one way to the slave, back to the master last heard from
                self._relay[1].destination = sender
            if sender not in self._to_slave:
                sock = self._relay[0] if self._relay is not None else self._socket(sender)[0]
                flow = _Flow(sock, self.target, self._counts["to_slave"], self.hold)
                self._to_slave[sender] = flow
                self._flows.append(flow)
            if self.dcp and len(data) == NETWORK_INFO.size and data[0] in NETWORK_INFO_TYPES:
                data = self._rewrite(data)
            self._admit("to_slave", self._to_slave[sender], data)

    def _rewrite(self, data):
        """A CFG_*_network_information PDU pointing the slave's data through the proxy."""
        kind, seq, receiver, data_id, protocol, port, ip = NETWORK_INFO.unpack(data)
        if kind == CFG_TARGET_NETWORK_INFORMATION:
            wanted = (str(ipaddress.IPv4Address(ip)), port)
            if wanted not in self._returns:
                self._returns[wanted] = self._socket(wanted)[0].getsockname()
            host, port = self._returns[wanted]
        else:
            host, port = self.target
        with self._lock:
            self._counts["to_slave"]["rewritten"] += 1
        return NETWORK_INFO.pack(kind, seq, receiver, data_id, protocol, port, int(ipaddress.IPv4Address(host)))

    def _admit(self, direction, flow, data):
        """The draws for one datagram (always four, so that each decision depends only on its rank)."""
        draw = self._random[direction].random
        lost, jitter, twice, hold = draw() < self.loss, draw(), draw() < self.duplicate, draw() < self.reorder
        with self._lock:
            flow.counts["received"] += 1
            if lost:
                flow.counts["lost"] += 1
                return
            release = max(time.perf_counter() + self.delay + self.jitter * jitter, flow.last_release)
            if self.burst:
                release = math.ceil(release / self.burst) * self.burst
            flow.last_release = release
            flow.queue.append((release, data, 2 if twice else 1, hold))


def _address(text):
    host, _, port = text.rpartition(":")
    return host or "127.0.0.1", _port(port)


def _port(text):
    try:
        port = int(text)
    except ValueError:
        port = -1
    if not 0 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"{text!r} is not a port number (0-65535)")
    return port


def _probability(text):
    return _number(text, 1, "a probability in [0, 1]")


def _milliseconds(text):
    return _number(text, 60000, "a time in [0, 60000] ms") / 1e3


def _seconds(text):
    return _number(text, 86400, "a time in [0, 86400] s")


def _number(text, largest, what):
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not 0 <= value <= largest:
        raise argparse.ArgumentTypeError(f"{text!r} is not {what}")
    return value


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m cosim.dcp.proxy", description=__doc__.split("\n\n")[0])
    parser.add_argument("--listen", type=_port, required=True, metavar="PORT", help="port the master sends to")
    parser.add_argument("--listen-host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    parser.add_argument("--to", type=_address, required=True, metavar="HOST:PORT", help="the slave's address")
    parser.add_argument("--delay-ms", type=_milliseconds, default=0.0, metavar="MS", help="fixed delay per datagram")
    parser.add_argument("--jitter-ms", type=_milliseconds, default=0.0, metavar="MS",
                        help="up to this much more delay, uniformly drawn")
    parser.add_argument("--loss", type=_probability, default=0.0, metavar="P", help="probability of dropping a datagram")
    parser.add_argument("--duplicate", type=_probability, default=0.0, metavar="P",
                        help="probability of sending it twice")
    parser.add_argument("--reorder", type=_probability, default=0.0, metavar="P",
                        help="probability of sending it after the next one of its flow")
    parser.add_argument("--hold-ms", type=_milliseconds, default=50.0, metavar="MS",
                        help="longest a reordered datagram waits for the next one (default 50)")
    parser.add_argument("--burst-ms", type=_milliseconds, default=0.0, metavar="MS",
                        help="send what is due only every MS ms, in bursts")
    parser.add_argument("--seed", type=int, default=0, help="seed of the draws (default 0)")
    parser.add_argument("--dcp", action="store_true",
                        help="DCP peers, plain PDUs: rewrite the network information so that data PDUs take "
                             "the proxy too (an authenticated PDU cannot be rewritten: use --relay-port)")
    parser.add_argument("--relay-port", type=_port, metavar="PORT",
                        help="DCP peers, authenticated or not: reach the slave from this port (0: any) and "
                             "rewrite nothing; give the master `reply_to: HOST:PORT` with the address "
                             "printed, where the slave answers it. The proxy holds no key")
    parser.add_argument("--every", type=_seconds, default=0.0, metavar="S", help="print the counts every S s")
    args = parser.parse_args(argv)
    signal.signal(signal.SIGTERM, _interrupt)
    try:
        proxy = UdpProxy(args.to, (args.listen_host, args.listen), delay=args.delay_ms, jitter=args.jitter_ms,
                         loss=args.loss, duplicate=args.duplicate, reorder=args.reorder, hold=args.hold_ms,
                         seed=args.seed, dcp=args.dcp, burst=args.burst_ms, relay_port=args.relay_port)
        with proxy:
            host, port = proxy.address
            print(f"proxy {host}:{port} -> {args.to[0]}:{args.to[1]} (Ctrl-C to stop)", flush=True)
            if proxy.relay_address is not None:
                relay = f"{proxy.relay_address[0]}:{proxy.relay_address[1]}"
                print(f"relay: the slave sees the master at {relay}; give the DCP unit `port: {port}` and "
                      f"`reply_to: {relay}`", flush=True)
            try:
                while True:
                    time.sleep(args.every or 3600)
                    if args.every:
                        print(_report(proxy.counts), flush=True)
            except KeyboardInterrupt:
                pass
    except (OSError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(_report(proxy.counts))
    return 0


def _interrupt(signum, frame):
    """SIGTERM ends the proxy as Ctrl-C does, with its counts printed."""
    raise KeyboardInterrupt


def _report(counts):
    return "; ".join(f"{d}: " + ", ".join(f"{c} {counts[d][c]}" for c in COUNTERS) for d in DIRECTIONS)


if __name__ == "__main__":
    sys.exit(main())
