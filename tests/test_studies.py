"""Many-seed studies: records identical serially and in a pool, cached, and what they measure."""

import pytest

from reflexlite.experiments import ExperimentConfig, ReflexParams, experiment_1
from reflexlite.protocol import ProtocolParams
from reflexlite.studies import first_reflexes, gain_scan, outcome, run_study, twitch_response

FAST = ExperimentConfig(protocol=ProtocolParams(n_smt=8, smt_wait=10.0, noise_step=0.5), reflex=ReflexParams(muscles=("RQ",)))


@pytest.mark.slow
def test_pool_and_serial_give_identical_records_and_the_cache_is_reused(tmp_path):
    serial = run_study(FAST, [0, 1], cache=tmp_path / "a", workers=1, thresholds=(0.1,))
    pooled = run_study([FAST], 2, cache=tmp_path / "b", workers=2, thresholds=(0.1,))
    assert pooled == [serial]
    files = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "a").iterdir()}
    assert len(files) == 2
    again = run_study(FAST, [0, 1], cache=tmp_path / "a", workers=1, thresholds=(0.1,))
    assert again == serial
    assert {p.name: p.stat().st_mtime_ns for p in (tmp_path / "a").iterdir()} == files  # nothing recomputed
    r = serial[0]
    assert r["seed"] == 0 and set(r["thresholds"]) == {"0.1"} and set(r["reflex"]) == {"RQ"}
    assert r["correct"] == (r["score"] == 1.0)
    assert r["reflex"]["RQ"]["stretch_cm"] < r["reflex"]["RQ"]["passive_stretch_cm"]


@pytest.mark.filterwarnings("ignore:motor\\(s\\) never active")  # 12 twitches on 12 muscles: a few go without
def test_a_threshold_refit_is_checked_against_the_experiments_own_table():
    # the leg's table is its prediction: the refit at another threshold is checked against it too
    # (it was checked against the thesis's hip table and raised: 'M_RHF' is not one of the motors)
    config = ExperimentConfig(body="leg", protocol=ProtocolParams(n_smt=12))
    record = outcome(config, 0, thresholds=(0.05,), test_reflexes=False)
    refit = record["thresholds"]["0.05"]
    assert refit["basis"] == "prediction" and record["basis"] == "prediction"
    assert refit["expected"] == record["expected"] and refit["either"] == record["either"]
    # the learner's own threshold (0.05): the refit is the same fit, the same check
    assert {k: refit[k] for k in ("correct", "score", "learned")} == {k: record[k] for k in ("correct", "score", "learned")}


@pytest.mark.filterwarnings("ignore:motor\\(s\\) never active")
def test_the_reflex_records_stretch_the_body_of_the_configuration():
    # the passive stretch and the open-loop first window used the hip's names whatever the body
    # (the leg's RHF raised: muscle must be one of RQ, RB, LQ, LB)
    config = ExperimentConfig(body="leg", protocol=ProtocolParams(n_smt=12), reflex=ReflexParams(muscles=("RHF",)))
    reflex = outcome(config, 0)["reflex"]["RHF"]
    assert reflex["passive_stretch_cm"] > 0.1
    first = first_reflexes(config, 0, muscles=("RHF",))["rules"]["thesis"]["RHF"]
    # myotatic reflex and reciprocal inhibition in the first window
    assert first["command"] > 0 > first["antagonist"]
    # the first window off the open-loop stretch is the closed loop's (nothing commanded before it)
    assert first["command"] == pytest.approx(reflex["activations"][0], rel=1e-6)


def test_twitch_response_matches_figures_6_and_7():
    result = experiment_1(0, test_reflexes=False)
    for muscle in ("RQ", "RB", "LQ", "LB"):
        r = twitch_response(result.recording, result.plan.twitches, muscle)
        assert r["own_force"] > 50 * r["antagonist_force"]
        assert r["shorten_cm"] < 0 < r["lengthen_cm"]
    assert twitch_response(result.recording, (), "RQ") is None


def test_gain_scan_first_command_is_proportional_to_the_gain():
    scan = gain_scan(FAST, 0, gains=(0.5, 1.0, 2.0), n_commands=3)
    first = [g["commands"][0] for g in scan["gains"]]
    # the first window is averaged before any reflex acts: the same derivatives at every gain
    assert first[0] == pytest.approx(first[1] / 2) and first[2] == pytest.approx(2 * first[1])
    assert all(len(g["commands"]) == 3 for g in scan["gains"])


def test_bad_study_input():
    with pytest.raises(ValueError, match="function"):
        run_study(FAST, 1, function="nope")
    with pytest.raises(ValueError, match="ExperimentConfig"):
        run_study(["hill"], 1)


def test_a_corrupt_cache_file_is_recomputed_with_a_warning(tmp_path):
    first = run_study(FAST, [0], cache=tmp_path, workers=1, test_reflexes=False)
    (path,) = tmp_path.glob("*.json")
    path.write_text('{"seed": 0, "corr')
    with pytest.warns(RuntimeWarning, match="is not valid JSON; computing it again"):
        again = run_study(FAST, [0], cache=tmp_path, workers=1, test_reflexes=False)
    assert again == first and list(again[0]) == list(first[0])  # same record, same key order


@pytest.mark.slow
@pytest.mark.parametrize("workers", [1, 2])
def test_an_error_in_a_run_is_raised(tmp_path, workers):
    with pytest.raises(ValueError, match="threshold must lie in"):
        run_study(FAST, [0, 1], cache=tmp_path, workers=workers, test_reflexes=False, thresholds=(5.0,))
    assert not list(tmp_path.glob("*.json"))
    with pytest.raises(ValueError, match="seeds"):
        run_study(FAST, [1.5])
