"""``reflexlite experiment``: its output directory all or nothing, and the muscle and rule overrides recorded.
"""

import errno
import glob
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from reflexlite import load_recording
from reflexlite.cli import main
from reflexlite.experiments.outputs import verify_output

FILES = {"connectivity.json", "manifest.json", "recording.npz", "reflex_test.npz", "reflex_test_without_force.npz"}
FIGURES = {"motor_activity.png", "connectivity.png", "reflex_test.png"}


def _run(tmp_path, *argv):
    out = tmp_path / "out"
    code = main(["experiment", *argv, "--out", str(out), "--no-figures"])
    return code, out


@pytest.mark.slow
def test_experiment_directory_is_complete_with_a_manifest(tmp_path, capsys):
    out = tmp_path / "e1"
    assert main(["experiment", "1", "--out", str(out)]) == 0
    assert set(os.listdir(out)) == FILES | FIGURES
    manifest = verify_output(out)
    assert manifest["experiment"] == "experiment_1" and manifest["seed"] == 0
    assert manifest["parameters"]["protocol"]["n_smt"] == 30 and manifest["reflexlite_version"]
    assert set(manifest["files"]) == (FILES | FIGURES) - {"manifest.json"}
    rec = load_recording(out / "recording.npz")
    assert rec.metadata["experiment"] == "experiment_1" and rec.metadata["seed"] == 0
    assert rec.metadata["parameters"] == manifest["parameters"]
    assert [p.name for p in tmp_path.iterdir()] == ["e1"]  # no staging left beside it

    # the same command again replaces it; --no-figures removes the old figures with it
    assert main(["experiment", "1", "--out", str(out), "--no-figures"]) == 0
    assert set(os.listdir(out)) == FILES and verify_output(out)["seed"] == 0
    # another seed is refused, and --overwrite replaces the set but keeps a file of the user's
    (out / "notes.txt").write_text("mine")
    capsys.readouterr()
    assert main(["experiment", "1", "--seed", "1", "--out", str(out), "--no-figures"]) == 2
    assert "--overwrite" in capsys.readouterr().err
    assert main(["experiment", "1", "--seed", "1", "--out", str(out), "--no-figures", "--overwrite"]) == 0
    assert verify_output(out)["seed"] == 1 and (out / "notes.txt").read_text() == "mine"


@pytest.mark.slow
def test_changed_or_missing_files_make_a_directory_incomplete(tmp_path):
    out = tmp_path / "e"
    assert main(["experiment", "1", "--out", str(out), "--no-figures"]) == 0
    data = (out / "connectivity.json").read_bytes()
    (out / "connectivity.json").write_bytes(data.replace(b"experiment_1", b"experiment_2"))
    with pytest.raises(ValueError, match="connectivity.json differs"):
        verify_output(out)
    (out / "connectivity.json").write_bytes(data)
    verify_output(out)
    (out / "manifest.json").unlink()
    with pytest.raises(ValueError, match="incomplete: it has no valid manifest.json"):
        verify_output(out)


@pytest.mark.slow
def test_an_error_part_way_leaves_the_directory_as_it_was(tmp_path, monkeypatch, capsys):
    out = tmp_path / "e"
    assert main(["experiment", "1", "--out", str(out), "--no-figures"]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    from matplotlib.figure import Figure

    def broken(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Figure, "savefig", broken)
    assert main(["experiment", "1", "--out", str(out)]) == 3
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert [p.name for p in tmp_path.iterdir()] == ["e"]


def _start_experiment(out, *extra):
    return subprocess.Popen([sys.executable, "-m", "reflexlite", "experiment", "2", "--seed", "7", "--out",
                             str(out), *extra], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for(proc, pattern, timeout=120):
    deadline = time.monotonic() + timeout
    while not glob.glob(pattern):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, f"{pattern} never appeared"
        time.sleep(0.002)


@pytest.mark.slow
def test_ctrl_c_during_experiment_one_line_exit_130_nothing_written(tmp_path):
    out = tmp_path / "e2"
    proc = _start_experiment(out)
    try:
        _wait_for(proc, str(tmp_path / ".reflexlite-staging-e2.*"))  # staged: the work has started
        proc.send_signal(signal.SIGINT)
        _, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, stderr
    assert stderr.strip().splitlines() == [f"reflexlite: interrupted; {str(out)!r} left as it was"]
    assert os.listdir(tmp_path) == []


def test_ctrl_c_right_after_staging_leaves_nothing(tmp_path, monkeypatch, capsys):
    # the interrupt lands just after the staging directory is made, before the with block
    # is entered (so __exit__ does not run): the one window the test above hits only
    # under load
    import pathlib

    made = pathlib.Path.mkdir

    def mkdir_then_interrupt(self, *args, **kwargs):
        made(self, *args, **kwargs)
        if self.name.startswith(".reflexlite-staging"):
            raise KeyboardInterrupt

    monkeypatch.setattr(pathlib.Path, "mkdir", mkdir_then_interrupt)
    assert main(["experiment", "1", "--out", str(tmp_path / "e"), "--no-figures"]) == 130
    assert capsys.readouterr().err.strip().endswith("left as it was")
    assert os.listdir(tmp_path) == []


@pytest.mark.slow
def test_sigkill_mid_write_leaves_the_old_set_then_a_rerun_cleans_up(tmp_path):
    out = tmp_path / "e"
    assert main(["experiment", "1", "--out", str(out), "--no-figures"]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    proc = _start_experiment(out, "--overwrite", "--no-figures")
    try:
        _wait_for(proc, str(out / ".reflexlite-staging-e.*" / "recording.npz"))  # the new recording is written
        proc.send_signal(signal.SIGKILL)
        proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == -signal.SIGKILL
    staged = [p.name for p in out.iterdir() if p.name.startswith(".reflexlite-staging")]
    assert len(staged) == 1  # the dead run's staging directory
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before  # old set, untouched
    assert verify_output(out)["experiment"] == "experiment_1"
    assert main(["experiment", "1", "--out", str(out), "--no-figures"]) == 0
    assert set(os.listdir(out)) == FILES  # the stale staging directory is gone


def test_existing_file_in_the_way_is_found_before_the_work(tmp_path, monkeypatch, capsys):
    from reflexlite import experiments

    monkeypatch.setitem(experiments.EXPERIMENTS, 1, lambda **kw: pytest.fail("the experiment ran"))
    (tmp_path / "o" / "connectivity.json").mkdir(parents=True)
    assert main(["experiment", "1", "--out", str(tmp_path / "o")]) == 2
    assert "connectivity.json there is not a regular file" in capsys.readouterr().err
    assert main(["experiment", "1", "--out", ""]) == 2
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["connectivity.json"]


@pytest.mark.slow
def test_muscle_override_and_rule_are_recorded(tmp_path, capsys):
    code, out = _run(tmp_path, "1", "--muscle", "physiological", "--rule", "differential", "--seed", "2")
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert "physiological muscles, differential rule" in captured.out
    assert "the physiological table" in captured.out
    data = json.loads((out / "connectivity.json").read_text())
    assert (data["muscle"], data["experiment_muscle"], data["muscle_override"]) == ("physiological", "hill",
                                                                                  "physiological")
    # the rule and its parameters, the rule's defaults resolved
    assert (data["rule"], data["rule_params"], data["threshold"], data["max_lag"]) == ("differential", {}, 0.2, 10)
    assert data["seed"] == 2
    # the reflex test ran on the physiological muscle, with a warning about eq. 10's units
    assert set(data["reflex_tests"]) == {"RQ", "RB", "LQ", "LB"}
    assert "reflexlite: warning: reflex test with the differential rule" in captured.err


@pytest.mark.slow
def test_own_muscle_records_no_override_and_hebbian_takes_the_seed(tmp_path, capsys):
    code, out = _run(tmp_path, "3", "--rule", "hebbian", "--seed", "4")
    assert code == 0, capsys.readouterr().err
    data = json.loads((out / "connectivity.json").read_text())
    assert (data["muscle"], data["experiment_muscle"], data["muscle_override"]) == ("eccerobot", "eccerobot", None)
    assert data["rule"] == "hebbian" and data["rule_params"]["seed"] == 4 and data["threshold"] == 0.04
    assert data["max_lag"] is None


@pytest.mark.slow
def test_default_is_the_thesis_rule_on_the_experiments_own_muscle(tmp_path, capsys):
    code, out = _run(tmp_path, "2", "--p", "0.0")
    captured = capsys.readouterr()
    assert code == 0 and "hill muscles, thesis rule" in captured.out and "warning" not in captured.err
    data = json.loads((out / "connectivity.json").read_text())
    assert (data["rule"], data["threshold"], data["max_lag"], data["muscle_override"]) == ("thesis", 0.05, 5, None)


@pytest.mark.parametrize(("option", "value"), [("--muscle", "mujoco"), ("--rule", "oja"), ("--muscle", "")])
def test_bad_names_exit_2_with_one_line(tmp_path, capsys, option, value):
    code, out = _run(tmp_path, "1", option, value)
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert code == 2 and captured.out == ""
    assert len(lines) == 1 and lines[0].startswith("reflexlite: error:") and option in lines[0]
    assert not out.exists()
