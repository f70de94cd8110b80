"""The reflexlite command line: good runs, and one-line errors with exit 2 on bad input."""

import json
import subprocess
import sys

import numpy as np
import pytest

from reflexlite import load_recording
from reflexlite.cli import EXIT_CODES, build_parser, main


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "reflexlite.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=600)


@pytest.mark.slow
def test_experiment_1_writes_everything(tmp_path):
    out = tmp_path / "exp1"
    proc = run_cli("experiment", "1", "--seed", "1", "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert "M_RQ" in proc.stdout and "L_LB" in proc.stdout and "match the thesis" in proc.stdout
    for name in ("recording.npz", "connectivity.json", "reflex_test.npz", "reflex_test_without_force.npz",
                 "motor_activity.png", "connectivity.png", "reflex_test.png"):
        assert (out / name).stat().st_size > 0, name
    data = json.loads((out / "connectivity.json").read_text())
    for key in ("motors", "sensors", "C", "A", "Q", "noise_bounds", "threshold", "max_lag"):
        assert key in data
    assert len(data["Q"]) == len(data["motors"]) == 4 and len(data["Q"][0]) == len(data["sensors"]) == 8
    check = data["check"]
    assert check["correct"] is True and check["score"] == 1.0 and check["wrong_signs"] == 0
    assert "per-entry score 1.000" in proc.stdout
    reflex = data["reflex"]
    assert reflex["stretched"] == "RQ" and set(data["reflex_tests"]) == {"RQ", "RB", "LQ", "LB"}
    assert len(reflex["force_parts"]) == len(reflex["length_parts"]) == len(reflex["activations"])
    assert reflex["force_contribution"] > 0
    rec = load_recording(out / "recording.npz")
    assert rec.duration == pytest.approx(655.0)
    assert not list(out.glob(".*"))  # no temporary files left


@pytest.mark.slow
def test_experiment_2_and_3_without_figures(tmp_path):
    assert main(["experiment", "2", "--p", "0.1", "--seed", "2", "--out", str(tmp_path / "e2"), "--no-figures"]) == 0
    assert json.loads((tmp_path / "e2" / "connectivity.json").read_text())["perturbation_probability"] == 0.1
    assert not list((tmp_path / "e2").glob("*.png"))
    assert main(["experiment", "3", "--out", str(tmp_path / "e3"), "--no-figures"]) == 0
    assert json.loads((tmp_path / "e3" / "connectivity.json").read_text())["muscle"] == "eccerobot"


@pytest.mark.parametrize("suffix", ["npz", "csv"])
def test_learn_prints_matrices_and_writes_json(short_recording, tmp_path, suffix, capsys):
    out = tmp_path / "c.json"
    assert main(["learn", str(short_recording / f"rec.{suffix}"), "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "adjacency A" in printed and "quantified connectivity Q" in printed
    data = json.loads(out.read_text())
    assert data["threshold"] == 0.05 and data["max_lag"] == 5 and data["rest_until"] == 20.0
    assert np.sign(data["Q"][0][4]) == 1  # L_RQ excites M_RQ


def test_learn_gives_the_same_result_from_csv_and_npz(short_recording, tmp_path):
    for suffix in ("csv", "npz"):
        assert main(["learn", str(short_recording / f"rec.{suffix}"), "--json", str(tmp_path / f"{suffix}.json")]) == 0
    a, b = (json.loads((tmp_path / f"{s}.json").read_text()) for s in ("csv", "npz"))
    # same data bit for bit; summation order may differ by an ulp with the array layout
    np.testing.assert_array_equal(load_recording(short_recording / "rec.csv").sensor,
                                  load_recording(short_recording / "rec.npz").sensor)
    np.testing.assert_allclose(a["Q"], b["Q"], rtol=1e-12)
    assert a["A"] == b["A"] and a["C"] == b["C"]


def _write(path, text):
    path.write_text(text)
    return path


def bad_inputs(tmp_path, short_recording):
    rec = str(short_recording / "rec.npz")
    good_header = "time,M_RQ,F_RQ\n"
    return {
        "missing file": ["learn", str(tmp_path / "nope.csv")],
        "no time column": ["learn", str(_write(tmp_path / "a.csv", "t,M_RQ,F_RQ\n0,0,0\n"))],
        "no motor column": ["learn", str(_write(tmp_path / "b.csv", "time,F_RQ,L_RQ\n0,0,0\n"))],
        "NaN cell": ["learn", str(_write(tmp_path / "c.csv", good_header + "0,0,0\n0.05,nan,0\n"))],
        "ragged row": ["learn", str(_write(tmp_path / "d.csv", good_header + "0,0,0\n0.05,0\n"))],
        "unsupported suffix": ["learn", str(_write(tmp_path / "e.txt", good_header))],
        "too short rest phase": ["learn", str(_write(tmp_path / "f.csv", good_header + "0,0,0\n0.05,1,0\n"))],
        "negative threshold": ["learn", rec, "--threshold", "-0.1"],
        "threshold not a number": ["learn", rec, "--threshold", "abc"],
        "negative max lag": ["learn", rec, "--max-lag", "-2"],
        "rest-until past the end": ["learn", rec, "--rest-until", "1e6"],
        "json into missing folder": ["learn", rec, "--json", str(tmp_path / "no" / "dir" / "c.json")],
        "json is a directory": ["learn", rec, "--json", str(tmp_path)],
        "rest-until not a number": ["learn", rec, "--rest-until", "nan"],
        "unknown experiment": ["experiment", "4", "--out", str(tmp_path / "x")],
        "missing --out": ["experiment", "1"],
        "p outside [0, 1]": ["experiment", "2", "--p", "1.5", "--out", str(tmp_path / "x")],
        "p for experiment 1": ["experiment", "1", "--p", "0.2", "--out", str(tmp_path / "x")],
        "negative seed": ["experiment", "1", "--seed", "-1", "--out", str(tmp_path / "x")],
        "out is a file": ["experiment", "1", "--out", str(_write(tmp_path / "file.txt", "x"))],
        "unknown command": ["simulate"],
    }


def test_bad_inputs_exit_2_with_one_line(tmp_path, short_recording, capsys):
    cases = bad_inputs(tmp_path, short_recording)
    assert len(cases) >= 10
    for label, argv in cases.items():
        code = main(argv)
        captured = capsys.readouterr()
        lines = captured.err.strip().splitlines()
        assert code == 2, label
        assert captured.out == "", label  # nothing printed before the error
        assert len(lines) == 1 and lines[0].startswith("reflexlite: error:"), (label, captured.err)
        assert "Traceback" not in captured.err
    # nothing half-written: no json anywhere and no stray directory
    assert not list(tmp_path.rglob("*.json"))
    assert not (tmp_path / "x").exists()


@pytest.mark.slow
def test_bad_input_through_the_console_entry_point(tmp_path):
    proc = run_cli("learn", tmp_path / "missing.npz")
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "missing.npz" in proc.stderr and "Traceback" not in proc.stderr


def test_exit_codes_are_documented_in_help_and_readme():
    from pathlib import Path

    helps = [build_parser().format_help()]
    sub = build_parser()._subparsers._group_actions[0].choices
    helps += [sub[name].format_help() for name in ("experiment", "learn", "animate")]
    readme = (Path(__file__).parent.parent / "README.md").read_text()
    for code in EXIT_CODES:
        for text in helps:
            assert f"{code:>3}  " in text
        assert f"| {code} |" in readme


def test_an_internal_error_is_one_line_and_exit_4(short_recording, monkeypatch, capsys):
    from reflexlite import cli

    monkeypatch.setattr(cli, "_run_learn", lambda args, out: {}["missing"])
    assert main(["learn", str(short_recording / "rec.npz")]) == 4
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("reflexlite: internal error: KeyError")


@pytest.mark.slow
def test_exit_2_for_bad_usage_through_the_console_script():
    proc = subprocess.run([sys.executable, "-m", "reflexlite", "learn"], capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
