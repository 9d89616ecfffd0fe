"""fmus/replay/model.py: the values of a replay table (linear, zoh, offset, outside the table) against
numbers computed by hand, and every check of the data file with the message it gives."""
import numpy as np
import pytest

from fmus.replay.model import ReplayError, ReplayTable

TABLE = "time,q_1,qd_1\n0,0,1\n1,10,2\n2,40,2\n"


def table(tmp_path, text=TABLE, name="j.csv", **options):
    path = tmp_path / name
    path.write_text(text)
    return ReplayTable.read(path, **options)


def error(tmp_path, text, name="j.csv", **options):
    with pytest.raises(ReplayError) as info:
        table(tmp_path, text, name, **options)
    return str(info.value)


@pytest.mark.parametrize("t, q, qd", [(0.0, 0.0, 1.0), (0.5, 5.0, 1.5), (1.0, 10.0, 2.0), (1.25, 17.5, 2.0),
                                      (2.0, 40.0, 2.0)])
def test_linear_is_the_straight_line_between_the_samples(tmp_path, t, q, qd):
    values, in_range = table(tmp_path).value(t)
    assert values.tolist() == pytest.approx([q, qd], abs=1e-12) and in_range


@pytest.mark.parametrize("t, q", [(0.0, 0.0), (0.5, 0.0), (0.999, 0.0), (1.0, 10.0), (1.999, 10.0), (2.0, 40.0)])
def test_zoh_holds_the_last_sample_at_or_before_t(tmp_path, t, q):
    assert table(tmp_path).value(t, hold="zoh")[0][0] == q


def test_zoh_takes_a_sample_that_a_communication_point_lands_on_up_to_rounding(tmp_path):
    tab = table(tmp_path, "time,a\n" + "".join(f"{k / 100:g},{k}\n" for k in range(11)))
    t = 0.06 + 0.01                       # 0.06999999999999999 < 0.07
    assert t < 0.07 and tab.value(t, hold="zoh")[0][0] == 7.0


def test_the_offset_moves_the_table_later(tmp_path):
    """outputs at t = the table at t - time_offset."""
    tab = table(tmp_path)
    assert tab.value(2.5, time_offset=2.0)[0].tolist() == pytest.approx([5.0, 1.5])
    assert tab.value(0.5, time_offset=-1.0)[0].tolist() == pytest.approx([25.0, 2.0])


def test_outside_the_table_the_end_samples_are_held_and_in_range_is_0(tmp_path):
    tab = table(tmp_path)
    for t, expected in [(-1.0, [0.0, 1.0]), (3.0, [40.0, 2.0]), (100.0, [40.0, 2.0])]:
        for hold in ("linear", "zoh"):
            values, in_range = tab.value(t, hold=hold)
            assert values.tolist() == expected and not in_range
    assert tab.value(0.5, time_offset=1.0) == (pytest.approx([0.0, 1.0]), False)


def test_a_run_that_jumps_back_and_forth_finds_the_same_values(tmp_path):
    times = np.linspace(0.0, 10.0, 1001)
    text = "time,s\n" + "".join(f"{float(t)!r},{float(np.sin(t))!r}\n" for t in times)
    tab = table(tmp_path, text)
    rng = np.random.default_rng(1)
    for t in list(np.arange(0.0, 10.0, 0.0037)) + list(rng.uniform(-1.0, 11.0, 300)):
        assert tab.value(t)[0][0] == pytest.approx(np.interp(t, times, np.sin(times)), abs=1e-12)


def test_parquet_reads_as_the_csv(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    csv = table(tmp_path)
    pq.write_table(pa.table({"time": [0.0, 1.0, 2.0], "q_1": [0, 10, 40], "qd_1": [1.0, 2.0, 2.0]}),
                   tmp_path / "j.parquet")
    parquet = ReplayTable.read(tmp_path / "j.parquet")
    assert parquet.names == csv.names
    assert np.array_equal(parquet.times, csv.times) and np.array_equal(parquet.values, csv.values)


def test_time_going_back_names_the_line_and_both_times(tmp_path):
    message = error(tmp_path, "time,a\n0,1\n0.5,2\n\n0.4,3\n")
    assert message == (f"{tmp_path / 'j.csv'}:5: time goes back: time = 0.4 s after 0.5 s at line 3; time must be "
                       "strictly increasing")
    assert "time repeats: time = 0.5 s after 0.5 s at line 3" in error(tmp_path, "time,a\n0,1\n0.5,2\n0.5,3\n")


@pytest.mark.parametrize("cell, said", [("nan", "a = nan"), ("inf", "a = inf"), ("", "a is empty"),
                                        ("x1", "a is 'x1', not a number")])
def test_a_value_that_is_not_a_finite_number_names_the_line_and_the_column(tmp_path, cell, said):
    message = error(tmp_path, f"time,a,b\n0,1,2\n0.1,{cell},2\n")
    assert message.startswith(f"{tmp_path / 'j.csv'}:3: {said}")
    assert "finite number" in message


def test_nan_in_parquet_names_the_row(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    pq.write_table(pa.table({"time": [0.0, 1.0, 2.0], "b": [0.0, float("nan"), 1.0]}), tmp_path / "x.parquet")
    with pytest.raises(ReplayError, match=r"x\.parquet: row 2: b = nan"):
        ReplayTable.read(tmp_path / "x.parquet")


def test_a_gap_names_the_time_and_the_gap(tmp_path):
    text = "time,a\n" + "".join(f"{k / 10:g},{k}\n" for k in range(10)) + "2.5,1\n"
    message = error(tmp_path, text)
    assert message.startswith(f"{tmp_path / 'j.csv'}:12: a gap of 1.6 s from time = 0.9 s to 2.5 s, larger than "
                              "max_gap = 1 s (default: 10 x the median step")
    assert "max_gap = 0.5 s" in error(tmp_path, "time,a\n0,1\n0.1,1\n0.7,1\n", max_gap=0.5)
    assert table(tmp_path, text, max_gap=0).value(2.0)[1]          # 0: any gap
    assert table(tmp_path, text, max_gap=2.0).max_gap == 2.0


@pytest.mark.parametrize("header, said", [
    ("time,q 1", "the column name 'q 1' is not a valid variable name"),
    ("time,1q", "the column name '1q' is not a valid variable name"),
    ("time,in_range", "the column name 'in_range' is reserved"),
    ("time,a,a", "the column 'a' appears twice in the header"),
    ("t,a", "no time column 'time'; the columns are t, a (give `time_column: t` if the first one is the time)"),
    ("time", "there is no data column beside the time column 'time'"),
])
def test_a_bad_header_is_refused(tmp_path, header, said):
    values = ",".join(["0"] * len(header.split(",")))
    assert said in error(tmp_path, f"{header}\n{values}\n")


def test_names_with_dots_and_indices_are_columns(tmp_path):
    tab = table(tmp_path, "time,vehicle.x,q[1]\n0,1,2\n")
    assert tab.names == ["vehicle.x", "q[1]"] and tab.value(5.0) == (pytest.approx([1.0, 2.0]), False)


def test_another_time_column(tmp_path):
    tab = table(tmp_path, "a,t_s\n5,0\n6,1\n", time_column="t_s")
    assert tab.names == ["a"] and tab.value(0.5)[0].tolist() == [5.5]


@pytest.mark.parametrize("text, said", [("", "the file is empty"), ("time,a\n", "a header but no data rows"),
                                        ("time,a\n0,1\n1,2,3\n", ":3: 3 values for 2 columns")])
def test_an_empty_or_ragged_file_is_refused(tmp_path, text, said):
    assert said in error(tmp_path, text)


def test_a_missing_file_and_an_unknown_hold(tmp_path):
    with pytest.raises(ReplayError, match="does not exist"):
        ReplayTable.read(tmp_path / "none.csv")
    with pytest.raises(ReplayError, match="unknown hold 'cubic'; choose linear or zoh"):
        table(tmp_path).value(0.0, hold="cubic")
