"""Recordings as pandas DataFrames: columns, units and metadata, exact round trips."""

import numpy as np
import pytest

from reflexlite import BodyModel, Recording, load_recording, simulate
from reflexlite.learning import ConnectivityLearner
from reflexlite.protocol import ProtocolParams, learning_schedule

pd = pytest.importorskip("pandas")


@pytest.fixture(scope="module")
def rec():
    plan = learning_schedule(ProtocolParams(n_smt=8, smt_wait=10.0), seed=3)
    return simulate(BodyModel(), plan.schedule)


def test_to_dataframe_columns_units_and_metadata(rec):
    df = rec.to_dataframe()
    assert list(df.columns) == ["time", *rec.motor_names, *rec.sensor_names]
    np.testing.assert_array_equal(df["F_RB"].to_numpy(), rec.channel("F_RB"))
    assert df.attrs["units"]["time"] == "s" and df.attrs["units"]["F_RQ"] == "N"
    assert df.attrs["units"]["L_RQ"] == "m" and df.attrs["metadata"]["generator"] == "reflexlite.simulation.simulate"
    first = float(rec.motor[0, 0])
    df.iloc[0, 1] = 99.0  # a copy: the recording is not changed
    assert rec.motor[0, 0] == first != 99.0


def test_dataframe_round_trip_is_exact(rec):
    back = Recording.from_dataframe(rec.to_dataframe())
    for name in ("time", "motor", "sensor"):
        np.testing.assert_array_equal(getattr(back, name), getattr(rec, name))
    assert back.names == rec.names and back.units == rec.units and back.metadata == rec.metadata


def test_pandas_reads_our_csv_and_the_learner_takes_it(rec, tmp_path):
    rec.save(tmp_path / "r.csv")
    df = pd.read_csv(tmp_path / "r.csv", comment="#")
    from_pandas = ConnectivityLearner().fit(Recording.from_dataframe(df, units=load_recording(
        tmp_path / "r.csv").units))
    direct = ConnectivityLearner().fit(rec)
    np.testing.assert_array_equal(from_pandas.A_, direct.A_)
    np.testing.assert_allclose(from_pandas.Q_, direct.Q_, rtol=1e-12)


def test_from_dataframe_time_index_and_nullable_columns():
    df = pd.DataFrame({"M_a": pd.array([0, 1, 0], dtype="Int64"), "s": [1.0, 2.0, 1.5]},
                      index=pd.Index([0.0, 0.05, 0.1], name="time"))
    rec = Recording.from_dataframe(df, units={"s": "V"})
    assert rec.motor_names == ("M_a",) and rec.units == {"s": "V"}
    np.testing.assert_array_equal(rec.time, [0.0, 0.05, 0.1])
    df.loc[0.05, "M_a"] = pd.NA
    with pytest.raises(ValueError, match=r"DataFrame: motor channel 'M_a' contains a non-finite value \(nan\) "
                                         r"at sample 1"):
        Recording.from_dataframe(df)


def test_select_keeps_the_units_of_the_kept_channels(rec):
    sub = rec.select(motors=["M_RQ"], sensors=["L_RQ"])
    assert sub.units == {"M_RQ": "1", "L_RQ": "m"}
    assert rec.time_slice(0, 1).units == rec.units
