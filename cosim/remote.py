"""A unit behind a TCP socket: the path for hardware in the loop.

The master talks to a unit server with one JSON object per line (protocol in docs/hil.md):

    -> {"op": "describe"}                       <- {"ok": true, "variables": [{name, vr, type, ...}]}
    -> {"op": "setup", "start": 0, "stop": 140} <- {"ok": true}
    -> {"op": "enter_init"} / {"op": "exit_init"} / {"op": "terminate"}
    -> {"op": "set", "type": "Real", "vrs": [..], "values": [..]}   (type: an FMI 2.0 type)
    -> {"op": "get", "type": "Real", "vrs": [..]} <- {"ok": true, "values": [..]}
    -> {"op": "step", "t": 1.0, "h": 0.01}
    any reply may be {"ok": false, "error": "message"}

`RemoteUnit` is the master's side; `serve` exposes one of our slaves (or any object with the same
methods) as such a server, which is what a hardware bridge implements in front of real thrusters or
a real vehicle (`python -m cosim serve UNIT --port N`).
"""
import json
import socket

from .errors import CosimError
from .units import Unit, UnitError, Variable, logged_errors
from .units.base import check_fmi_type

TIMEOUT_S = 10.0


class RemoteUnit(Unit):
    """A unit served over TCP at host:port, with the same calls as an FMU."""

    def __init__(self, name, address, timeout=TIMEOUT_S):
        self.name = name
        self.address = address
        host, _, port = address.rpartition(":")
        try:
            self._sock = socket.create_connection((host or "127.0.0.1", int(port)), timeout=timeout)
        except (OSError, ValueError) as exc:
            raise CosimError(f"cannot reach the remote unit at {address!r}: {exc}",
                             hint="start the unit's server first (e.g. `python -m cosim serve vehicle "
                                  "--port 5555`) and give its address as HOST:PORT") from None
        self._reader = self._sock.makefile("r", encoding="utf-8")
        self._time = None
        reply = self._request("describe", {})
        self.variables = {row["name"]: Variable.from_description(row) for row in reply["variables"]}

    @property
    def source(self):
        return f"tcp://{self.address}"

    def _request(self, op, payload):
        try:
            self._sock.sendall((json.dumps({"op": op, **payload}) + "\n").encode())
            line = self._reader.readline()
        except OSError as exc:
            raise UnitError(self.name, op, self._time, f"connection to {self.address} failed: {exc}") from None
        if not line:
            raise UnitError(self.name, op, self._time, f"the remote unit at {self.address} closed the connection")
        reply = json.loads(line)
        if not reply.get("ok"):
            raise UnitError(self.name, op, self._time, reply.get("error", "the remote unit reported an error"))
        return reply

    def setup(self, start_time, stop_time):
        self._request("setup", {"start": start_time, "stop": stop_time})

    def enter_initialization(self):
        self._request("enter_init", {})

    def exit_initialization(self):
        self._request("exit_init", {})

    def getter(self, fmi_type):
        check_fmi_type(fmi_type)
        return lambda vrs: self._request("get", {"type": fmi_type, "vrs": list(vrs)})["values"]

    def setter(self, fmi_type):
        check_fmi_type(fmi_type)
        return lambda vrs, values: self._request("set", {"type": fmi_type, "vrs": list(vrs),
                                                         "values": list(values)})

    def do_step(self, time, step):
        self._time = time
        self._request("step", {"t": time, "h": step})

    def terminate(self):
        if self._sock is None:
            return
        try:
            self._request("terminate", {})
        except CosimError:   # the server may already be gone at the end of a failed run
            pass
        self._sock.close()
        self._sock = None


def serve(slave, port, host="127.0.0.1", once=True, ready=None):
    """Serve `slave` (an object with our slaves' methods) to one master connection at a time."""
    handlers = {
        "describe": lambda m: {"variables": slave.describe()},
        "setup": lambda m: slave.setup_experiment(m["start"], m.get("stop"), None),
        "enter_init": lambda m: slave.enter_initialization_mode(),
        "exit_init": lambda m: slave.exit_initialization_mode(),
        "set": lambda m: _typed(slave, "set", m)(m["vrs"], m["values"]),
        "get": lambda m: {"values": _typed(slave, "get", m)(m["vrs"])},
        "step": lambda m: _step(slave, m),
        "terminate": lambda m: slave.terminate(),
    }
    with socket.create_server((host, port)) as server:
        if ready is not None:
            ready(server.getsockname()[1])
        while True:
            conn, _ = server.accept()
            with conn, conn.makefile("r", encoding="utf-8") as reader:
                for line in reader:
                    message = json.loads(line)
                    try:
                        result = handlers[message["op"]](message) or {}
                        reply = {"ok": True, **result}
                    except Exception as exc:  # every failure goes back to the master as a message
                        reply = {"ok": False, "error": f"{type(exc).__name__}: {exc}"}
                    conn.sendall((json.dumps(reply) + "\n").encode())
                    if message["op"] == "terminate":
                        break
            if once:
                return


def _typed(slave, verb, message):
    """The slave's get_<type> or set_<type> for the message's FMI type (Real if none is given)."""
    return getattr(slave, f"{verb}_{check_fmi_type(message.get('type', 'Real')).lower()}")


def _step(slave, message):
    if slave.do_step(message["t"], message["h"]) is False:
        errors = logged_errors(slave) if hasattr(slave, "log_queue") else []
        raise RuntimeError("; ".join(errors) or "the unit reported that the step failed")
