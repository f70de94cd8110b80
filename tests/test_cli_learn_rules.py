"""``reflexlite learn --rule``: the rule choice, its JSON record and the thesis/differential warning."""

import json
from pathlib import Path

import pytest

from reflexlite import BodyModel, simulate
from reflexlite.cli import main
from reflexlite.protocol import ProtocolParams, learning_schedule

COUNTEREXAMPLE = Path(__file__).parent / "data" / "mujoco_hip_after_seed0.csv"


@pytest.fixture(scope="module")
def hill_recording(tmp_path_factory):
    plan = learning_schedule(ProtocolParams(n_smt=8, smt_wait=10.0), seed=3)
    path = tmp_path_factory.mktemp("rec") / "hill.npz"
    simulate(BodyModel(), plan.schedule).save(path)
    return path


@pytest.mark.parametrize(("rule", "threshold", "max_lag", "params"), [
    ("thesis", 0.05, 5, {}),
    ("differential", 0.2, 10, {}),
    ("hebbian", 0.04, None, {"tau": 1.0, "init_scale": 0.01, "seed": 0, "record_every": 1.0}),
])
def test_json_records_the_rule_and_its_parameters(hill_recording, tmp_path, capsys, rule, threshold, max_lag, params):
    out = tmp_path / "c.json"
    assert main(["learn", str(hill_recording), "--rule", rule, "--json", str(out)]) == 0
    captured = capsys.readouterr()
    assert "quantified connectivity Q" in captured.out
    assert captured.err == ""  # the rules agree on the Hill hip: no warning
    data = json.loads(out.read_text())
    assert (data["rule"], data["threshold"], data["max_lag"], data["rule_params"]) == (rule, threshold, max_lag, params)
    assert data["opposite_signs"] == []
    assert data["Q"][0][4] > 0  # L_RQ excites M_RQ with every rule


def test_hebbian_seed_and_explicit_parameters(hill_recording, tmp_path):
    out = tmp_path / "h.json"
    assert main(["learn", str(hill_recording), "--rule", "hebbian", "--seed", "5", "--threshold", "0.1",
                 "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["rule_params"]["seed"] == 5 and data["threshold"] == 0.1


def test_warns_where_thesis_and_differential_disagree(tmp_path, capsys):
    out = tmp_path / "c.json"
    assert main(["learn", str(COUNTEREXAMPLE), "--json", str(out)]) == 0
    lines = capsys.readouterr().err.strip().splitlines()
    assert all(line.startswith("reflexlite: warning: ") for line in lines)
    # three connections, one line each, then the count of all five
    assert len(lines) == 4
    assert lines[0].startswith("reflexlite: warning: M_RQ -> F_RQ: the thesis rule learns Q = +0.0363 (lag 5), "
                               "the differential rule Q = -0.7")
    assert "disagree in sign on 5 connection(s) that both find (3 shown)" in lines[3]
    data = json.loads(out.read_text())
    assert len(data["opposite_signs"]) == 5
    assert {d["sensor"] for d in data["opposite_signs"][:4]} >= {"F_RQ", "F_RB"}
    # with --rule differential the same comparison is made (the thesis rule with its defaults)
    assert main(["learn", str(COUNTEREXAMPLE), "--rule", "differential"]) == 0
    assert len(capsys.readouterr().err.strip().splitlines()) == 4


@pytest.mark.parametrize("argv", [
    ["--rule", "oja"],
    ["--seed", "1"],
    ["--rule", "differential", "--seed", "1"],
    ["--rule", "hebbian", "--threshold", "-0.5"],
    ["--rule", "differential", "--threshold", "-1"],
])
def test_bad_rule_input_exits_2_with_one_line(hill_recording, tmp_path, capsys, argv):
    assert main(["learn", str(hill_recording), *argv, "--json", str(tmp_path / "x.json")]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and len(captured.err.strip().splitlines()) == 1
    assert captured.err.startswith("reflexlite: error:")
    assert not (tmp_path / "x.json").exists()
