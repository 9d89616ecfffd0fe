"""`serve UNIT`: one of our units (in process) or any FMU file as a DCP 1.0 slave over UDP/IPv4.

Registered in cosim/cli.py as `python -m cosim serve`. The DCPX it serves is written first (to
--dcpx-out, default build/UNIT.dcpx of the project, where the shipped DCP scenarios read it): give it to
the master (a scenario's `dcp: FILE.dcpx`, or a DCPLib master).
"""
import importlib
from pathlib import Path

import click

from ..build import DEFAULT_OUT
from ..catalog import CATALOG
from ..errors import CosimError
from ..units import FmuUnit, InProcessUnit
from . import dcpx
from .auth import load_key
from .pdu import OpMode
from .slave import DcpSlave

MODES = {"nrt": {OpMode.NRT}, "srt": {OpMode.SRT}, "both": {OpMode.NRT, OpMode.SRT}}


def unit_factory(unit):
    """A callable making a fresh Unit of a built-in name or an .fmu path (one per registration)."""
    if unit in CATALOG:
        entry = CATALOG[unit]
        slave_class = getattr(importlib.import_module(f"fmus.{entry.package}.{entry.module}"), entry.cls)
        return lambda: InProcessUnit(unit, slave_class)
    path = Path(unit)
    if path.suffix.lower() != ".fmu":
        raise CosimError(f"unknown unit {unit!r}", hint=f"give a built-in unit ({', '.join(CATALOG)}) or an .fmu file")
    FmuUnit(path.stem, path)                 # reads and checks its modelDescription.xml now
    return lambda: FmuUnit(path.stem, path)


def warm_up(unit, step):
    """One throw-away step of `unit` before serving: its kernels compile (or load from the cache) now,
    not in a master's first step, which an SRT master would see as a silent slave."""
    try:
        unit.setup(0.0, step)
        unit.enter_initialization()
        unit.exit_initialization()
        unit.do_step(0.0, step)
    finally:
        unit.terminate()


@click.command()
@click.argument("unit")
@click.option("--host", default="127.0.0.1", show_default=True, help="Address to bind (loopback unless told).")
@click.option("--port", type=click.IntRange(0, 65535), default=5555, show_default=True, help="UDP control port.")
@click.option("--mode", type=click.Choice(list(MODES)), default="both", show_default=True,
              help="Operating modes offered in the DCPX (NRT lockstep, SRT own clock).")
@click.option("--step", type=float, default=0.01, show_default=True,
              help="Default communication step written into the DCPX, s.")
@click.option("--key", help="Shared key: every PDU is authenticated (HMAC-SHA256, docs/hil.md).")
@click.option("--key-file", type=click.Path(dir_okay=False, path_type=Path), help="File holding the shared key.")
@click.option("--allow-remote", is_flag=True, help="Allow binding off loopback (needs a shared key).")
@click.option("--watchdog", type=float, default=0.5, show_default=True,
              help="SRT: seconds without a PDU from the master before the inputs go to their safe values.")
@click.option("--dcpx-out", type=click.Path(dir_okay=False, path_type=Path),
              help="Where to write the DCPX (default: UNIT.dcpx in the project's build/, beside build/fmus/).")
def serve(unit, host, port, mode, step, key, key_file, allow_remote, watchdog, dcpx_out):
    """Serve a built-in unit or an FMU file as a DCP slave (UDP); writes its DCPX first."""
    if watchdog <= 0:
        raise CosimError("--watchdog must be positive")
    secret = load_key(key, key_file)
    make_unit = unit_factory(unit)
    sample = make_unit()
    warm_up(sample, step)
    desc = dcpx.describe_unit(sample, host, port, step)
    desc.op_modes = MODES[mode]
    slave = DcpSlave(make_unit, desc, host, port, key=secret, allow_remote=allow_remote, watchdog=watchdog,
                     log=lambda line: click.echo(line, err=True))
    desc.port = slave.port
    out = dcpx_out or DEFAULT_OUT.parent / f"{Path(unit).stem}.dcpx"
    out.parent.mkdir(parents=True, exist_ok=True)
    dcpx.write(desc, out)
    modes = ", ".join(m.name for m in sorted(desc.op_modes)) + (", authenticated" if secret else "")
    click.echo(f"serving {unit} as a DCP slave on udp://{host}:{slave.port} ({modes}); DCPX: {out}; "
               "Ctrl-C to stop")
    try:
        slave.serve_forever()
    except KeyboardInterrupt:
        click.echo("stopped", err=True)
    finally:
        slave.close()
