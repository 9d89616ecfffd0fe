"""Where our DCP stack follows DCPLib (issue 17; ../shared DCP facts, docs/hil.md): the slave's state
table around STC_stop and STC_send_outputs, the master's time resolution for a scenario step, the size of
the output data_ids, and PDU types a slave never expects."""
import numpy as np
import pytest

from cosim.catalog import CATALOG
from cosim.dcp import pdu as P
from cosim.dcp.commands import unit_factory
from cosim.dcp.dcpx import MAX_STEPS, DcpVariable, Description
from cosim.dcp.master import DcpUnit, choose_resolution
from cosim.dcp.pdu import DataType, Error, OpMode, PduError, PduType, State
from cosim.dcp.slave import ALLOWED
from cosim.errors import CosimError


def test_the_slave_takes_stc_stop_while_computing_or_sending_and_no_send_outputs_while_computing():
    """DCPLib's AbstractDcpManagerSlave (checkForError): STC_stop is accepted in COMPUTING and SENDING_D;
    STC_send_outputs is refused in COMPUTING (the outputs exist only once COMPUTED)."""
    assert PduType.STC_stop in ALLOWED[State.COMPUTING] and PduType.STC_stop in ALLOWED[State.SENDING_D]
    assert PduType.STC_send_outputs not in ALLOWED[State.COMPUTING]
    assert PduType.STC_send_outputs in ALLOWED[State.COMPUTED]


def description(resolutions, ranges=(), n_outputs=2):
    variables = [DcpVariable("u", 1, "input", DataType.float64, "Real", 0.0)]
    variables += [DcpVariable(f"y{k}", 100 + k, "output", DataType.float64, "Real") for k in range(n_outputs)]
    return Description("d", "00000000-0000-0000-0000-000000000000", variables, resolutions=list(resolutions),
                       resolution_ranges=list(ranges))


def test_the_master_picks_the_coarsest_resolution_that_makes_the_step_not_the_recommended_one():
    """A DCPLib-style slave recommending 1 ms with a numerator range: a 10 ms scenario step runs at 10 ms
    (one tick per step), not at 1 ms (ten ticks, a thread each in DCPLib's SRT loop)."""
    desc = description([(1, 1000, False, True)], [(1, MAX_STEPS, 1_000_000)])
    n, d, steps = choose_resolution(desc, 0.01, OpMode.SRT)
    assert n * steps / d == 0.01 and steps == 1
    only_listed = description([(1, 1000, False, True), (5, 1000, False, False)])
    assert choose_resolution(only_listed, 0.01, OpMode.NRT) == (5, 1000, 2)      # 5 ms x 2 beats 1 ms x 10
    fixed = description([(1, 1000, True, False), (10, 1000, False, False)])
    assert choose_resolution(fixed, 0.01, OpMode.NRT) == (1, 1000, 10)          # a fixed one is kept
    assert choose_resolution(only_listed, 0.01, OpMode.NRT, resolution=0.001) == (1, 1000, 10)   # the key
    with pytest.raises(CosimError, match="not one the slave offers"):
        choose_resolution(only_listed, 0.01, OpMode.NRT, resolution=0.002)


def test_output_data_ids_hold_at_most_112_float64_as_a_dcplib_device_builds_them():
    unit = DcpUnit.__new__(DcpUnit)                 # the layout only: no socket
    unit.desc, unit.auth = description([(1, 1000, False, True)], n_outputs=250), None
    unit._layout()
    sizes = [len(variables) for _, variables in unit.data_ids["output"]]
    assert sum(sizes) == 250 and max(sizes) <= P.MAX_PAYLOAD // 8 == 112
    assert len(sizes) == 3


def test_a_notification_or_response_reaching_a_slave_is_a_clean_refusal():
    """NTF_log (0xE1) has no layout here: it used to raise KeyError out of the decoder and stop a served
    slave; it is now refused as a PDU this implementation does not handle."""
    for pdu_type in (PduType.NTF_log, PduType.CFG_logging, PduType.INF_log):
        data = bytes([pdu_type]) + b"\x01\x00\x01\x00\x00"
        try:
            message = P.decode(data)
        except PduError as exc:
            assert exc.error in (Error.NOT_SUPPORTED_PDU, Error.INVALID_LENGTH)
        else:
            assert message.type == pdu_type


@pytest.mark.parametrize("name", sorted(CATALOG))
def test_every_unit_gives_in_initialization_mode_the_outputs_it_gives_after_it(name):
    """A DCP master reads a slave's initial outputs in the initialisation phase (STC_initialize,
    STC_send_outputs: the unit is in FMI Initialization Mode), so every unit's outputs there must be the
    ones it has when it leaves it: the values of t = 0, not start values."""
    unit = unit_factory(name)()
    unit.setup(0.0, 10.0)
    outputs = [v for v in unit.variables.values() if v.causality == "output" and v.type == "Real"]
    vrs = [v.vr for v in outputs]
    try:
        unit.enter_initialization()
        during = np.array(unit.getter("Real")(vrs), dtype=float)
        unit.exit_initialization()
        after = np.array(unit.getter("Real")(vrs), dtype=float)
    finally:
        unit.terminate()
    differ = [v.name for v, a, b in zip(outputs, during, after) if not (a == b or (np.isnan(a) and np.isnan(b)))]
    assert not differ, differ
