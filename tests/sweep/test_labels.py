"""A sweep's columns as people read them (cosim/sweep/labels.py): words, pick-up numbers, units, cm."""
import pyarrow as pa

from cosim.sweep.labels import quantity, table_lines


def test_names_read_as_words_with_their_unit_and_lengths_in_cm():
    assert quantity("pickups.0.peak_heave_deviation_m") == ("peak heave deviation, pick-up 1 [cm]", 100.0)
    assert quantity("payload_kg") == ("payload [kg]", 1.0)
    assert quantity("rms_position_error_moving_m") == ("RMS position error moving [cm]", 100.0)
    assert quantity("max_pitch_error_deg") == ("max pitch error [deg]", 1.0)
    assert quantity("controller") == ("controller", 1.0)


def test_the_console_table_aligns_the_cases_in_the_shown_units():
    table = pa.table({"case": [0, 1], "payload_kg": [0.5, 2.25], "status": ["ok", "failed"],
                      "max_heave_error_m": [0.0123, None], "key": ["a", "b"]})
    lines = table_lines(table, ["payload_kg"], ["max_heave_error_m", "not_a_column"])
    assert lines[0].split("  ")[0] == "case" and lines[0].endswith("max heave error [cm]")
    assert lines[2].split() == ["0", "0.5", "ok", "1.23"] and lines[3].split() == ["1", "2.25", "failed", "-"]
    assert len({len(line) for line in lines}) == 1                     # aligned
