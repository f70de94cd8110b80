"""No data lost, no silent wrong answer (issue 11): output files, output directories, formats, exits."""

import errno
import glob
import json
import os
import signal
import stat
import subprocess
import sys
import time

import numpy as np
import pytest

from reflexlite import Recording, load_recording
from reflexlite._atomic import OutputError, write_text_atomic
from reflexlite.cli import EXIT_CODES, build_parser, main
from reflexlite.experiments.outputs import verify_output
from reflexlite.learning import ConnectivityLearner


@pytest.fixture
def rec_dir(short_recording):
    return short_recording


def _cli(*args, **kwargs):
    return subprocess.run([sys.executable, "-m", "reflexlite", *map(str, args)], capture_output=True, text=True,
                          timeout=600, **kwargs)


# ---------------------------------------------------------------- 1: learn --json never destroys a file


def test_json_over_the_input_is_refused_and_the_input_kept(rec_dir, tmp_path, capsys):
    src = tmp_path / "r.csv"
    src.write_bytes((rec_dir / "rec.csv").read_bytes())
    before = src.read_bytes()
    os.symlink(src, tmp_path / "link.json")
    os.link(src, tmp_path / "hard.json")
    for target in (tmp_path / "link.json", tmp_path / "hard.json"):
        assert main(["learn", str(src), "--json", str(target)]) == 2
        assert "refusing to overwrite" in capsys.readouterr().err
    # the input given through a link, the output its real name (which a recording's suffix also protects)
    assert main(["learn", str(tmp_path / "link.json"), "--json", str(src)]) == 2
    assert "recording's suffix" in capsys.readouterr().err
    os.symlink(src, tmp_path / "in.csv")
    os.symlink(src, tmp_path / "out.json")
    assert main(["learn", str(tmp_path / "in.csv"), "--json", str(tmp_path / "out.json")]) == 2
    assert "refusing to overwrite" in capsys.readouterr().err
    assert src.read_bytes() == before


def test_json_through_a_symlink_keeps_the_link_and_the_mode(rec_dir, tmp_path):
    target = tmp_path / "real.json"
    target.write_text("{}")
    os.chmod(target, 0o600)
    os.symlink(target, tmp_path / "latest.json")
    assert main(["learn", str(rec_dir / "rec.npz"), "--json", str(tmp_path / "latest.json")]) == 0
    assert (tmp_path / "latest.json").is_symlink()  # the link stays, its target has the new content
    assert "Q" in json.loads(target.read_text())
    assert stat.S_IMODE(target.stat().st_mode) == 0o600
    assert sorted(os.listdir(tmp_path)) == ["latest.json", "real.json"]  # no temporary left


def test_json_to_a_device_or_fifo_is_refused(rec_dir, tmp_path, capsys):
    before = os.stat("/dev/null")
    assert main(["learn", str(rec_dir / "rec.npz"), "--json", "/dev/null"]) == 2
    after = os.stat("/dev/null")
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev and after.st_ino == before.st_ino
    os.mkfifo(tmp_path / "pipe")
    assert main(["learn", str(rec_dir / "rec.npz"), "--json", str(tmp_path / "pipe")]) == 2
    assert stat.S_ISFIFO(os.stat(tmp_path / "pipe").st_mode)
    assert "FIFO" in capsys.readouterr().err.splitlines()[-1]


def test_json_dash_writes_standard_output(rec_dir, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["learn", str(rec_dir / "rec.npz"), "--json", "-"]) == 0
    captured = capsys.readouterr()
    data = json.loads(captured.out)  # nothing but the JSON on stdout
    assert data["motors"] == ["M_RQ", "M_RB", "M_LQ", "M_LB"]
    assert "adjacency A" in captured.err
    assert os.listdir(tmp_path) == []  # no file named '-'


def test_write_failure_names_the_target_and_leaves_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "x.json"
    target.write_text("old")

    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(OutputError) as info:
        write_text_atomic(target, "new")
    assert str(info.value) == f"cannot write {str(target)!r}: No space left on device"
    assert target.read_text() == "old" and os.listdir(tmp_path) == ["x.json"]


def test_output_failure_exits_3(rec_dir, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(os, "fsync", lambda fd: (_ for _ in ()).throw(OSError(errno.EIO, "I/O error")))
    assert main(["learn", str(rec_dir / "rec.npz"), "--json", str(tmp_path / "c.json")]) == 3
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "c.json" in lines[0] and ".tmp" not in lines[0]
    assert os.listdir(tmp_path) == []


def test_stale_temporaries_of_dead_processes_are_removed(tmp_path):
    dead = tmp_path / f".x.json.{2**22 + 12345}-{'a' * 32}.tmp"  # above any pid_max: no such process
    mine = tmp_path / f".x.json.{os.getpid()}-{'b' * 32}.tmp"  # a live process's: kept
    legacy_old, legacy_new = tmp_path / f".x.json.{'c' * 32}.tmp", tmp_path / f".x.json.{'d' * 32}.tmp"
    other = tmp_path / f".y.json.{2**22 + 12345}-{'e' * 32}.tmp"  # another target's: not this write's business
    for path in (dead, mine, legacy_old, legacy_new, other):
        path.write_text("partial")
    os.utime(legacy_old, (time.time() - 7200, time.time() - 7200))
    write_text_atomic(tmp_path / "x.json", "{}")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([mine.name, legacy_new.name, other.name, "x.json"])


def test_animate_never_writes_over_its_recording(rec_dir, tmp_path, capsys):
    src = tmp_path / "r.npz"
    src.write_bytes((rec_dir / "rec.npz").read_bytes())
    os.symlink(src, tmp_path / "movie.gif")
    assert main(["animate", str(src), "--out", str(tmp_path / "movie.gif")]) == 2
    assert "refusing to overwrite" in capsys.readouterr().err
    assert load_recording(src).n_samples > 0


# ---------------------------------------------------------------- 2, 7, 9: experiment outputs all or nothing

FILES = {"connectivity.json", "manifest.json", "recording.npz", "reflex_test.npz", "reflex_test_without_force.npz"}
FIGURES = {"motor_activity.png", "connectivity.png", "reflex_test.png"}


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


# ---------------------------------------------------------------- 5: silent wrong answers


def test_sensors_and_motors_select_columns(rec_dir, tmp_path):
    argv = ["learn", str(rec_dir / "rec.csv"), "--motors", "M_RQ,M_RB", "--sensors", "L_RQ,L_RB,F_RQ"]
    assert main([*argv, "--json", str(tmp_path / "c.json")]) == 0
    got = json.loads((tmp_path / "c.json").read_text())
    rec = load_recording(rec_dir / "rec.csv").select(motors=["M_RQ", "M_RB"], sensors=["L_RQ", "L_RB", "F_RQ"])
    want = ConnectivityLearner().fit(rec)
    assert got["motors"] == ["M_RQ", "M_RB"] and got["sensors"] == ["L_RQ", "L_RB", "F_RQ"]
    assert got["Q"] == want.Q_.tolist()


def test_sample_rate_rescales_time_in_samples(rec_dir, tmp_path):
    rec = load_recording(rec_dir / "rec.npz")
    np.savez(tmp_path / "steps.npz", time=np.arange(rec.n_samples), motor=rec.motor, sensor=rec.sensor,
             motor_names=np.array(rec.motor_names), sensor_names=np.array(rec.sensor_names))
    assert main(["learn", str(tmp_path / "steps.npz")]) == 2  # without it: an error, not false connections
    assert main(["learn", str(tmp_path / "steps.npz"), "--sample-rate", "20", "--json", str(tmp_path / "a.json")]) == 0
    assert main(["learn", str(rec_dir / "rec.npz"), "--json", str(tmp_path / "b.json")]) == 0
    a, b = (json.loads((tmp_path / n).read_text()) for n in ("a.json", "b.json"))
    assert a["A"] == b["A"] and np.allclose(a["Q"], b["Q"], rtol=1e-9)


def test_fit_warns_when_time_is_not_in_seconds(rec_dir):
    rec = load_recording(rec_dir / "rec.npz")
    ms = Recording(rec.time * 1000.0, rec.motor, rec.sensor, rec.motor_names, rec.sensor_names)
    with pytest.warns(RuntimeWarning, match="time does not look like seconds"):
        ConnectivityLearner().fit(ms, rest_until=20000.0)


# ---------------------------------------------------------------- 6: files say what they hold


def test_units_version_and_producer_in_both_formats(rec_dir):
    for name in ("rec.npz", "rec.csv"):
        rec = load_recording(rec_dir / name)
        assert rec.units["F_RQ"] == "N" and rec.units["L_LB"] == "m" and rec.units["M_RQ"] == "1"
    with np.load(rec_dir / "rec.npz") as z:
        assert int(z["format_version"]) == 1 and str(z["producer"]).startswith("reflexlite ")
        assert json.loads(str(z["units"]))["time"] == "s"
    first = (rec_dir / "rec.csv").read_text().splitlines()[0]
    info = json.loads(first.removeprefix("# reflexlite recording "))
    assert info["format_version"] == 1 and info["units"]["F_RQ"] == "N"


def test_files_without_the_new_fields_still_load(rec_dir, tmp_path):
    rec = load_recording(rec_dir / "rec.npz")
    np.savez(tmp_path / "old.npz", time=rec.time, motor=rec.motor, sensor=rec.sensor,
             motor_names=np.array(rec.motor_names), sensor_names=np.array(rec.sensor_names))
    lines = (rec_dir / "rec.csv").read_text().splitlines()[1:]  # a plain CSV: no comment line
    (tmp_path / "old.csv").write_text("\n".join(lines) + "\n")
    for name in ("old.npz", "old.csv"):
        old = load_recording(tmp_path / name)
        assert old.units == {}
        np.testing.assert_array_equal(old.sensor, rec.sensor)


def test_a_newer_format_is_a_clear_error(rec_dir, tmp_path):
    arrays = dict(np.load(rec_dir / "rec.npz"))
    arrays["format_version"] = np.array(7)
    np.savez(tmp_path / "new.npz", **arrays)
    with pytest.raises(ValueError, match=r"format version 7, newer than this reflexlite .* upgrade"):
        load_recording(tmp_path / "new.npz")


def test_metadata_takes_numpy_integers():
    rec = Recording([0.0], [[0.0]], [[0.0]], ["M_a"], ["s"], {"n": np.int64(3), "ok": np.bool_(True)})
    assert rec.metadata == {"n": 3, "ok": True} and type(rec.metadata["n"]) is int


# ---------------------------------------------------------------- 10: exit codes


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


def test_an_internal_error_is_one_line_and_exit_4(rec_dir, monkeypatch, capsys):
    from reflexlite import cli

    monkeypatch.setattr(cli, "_run_learn", lambda args, out: {}["missing"])
    assert main(["learn", str(rec_dir / "rec.npz")]) == 4
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("reflexlite: internal error: KeyError")


def test_exit_2_for_bad_usage_through_the_console_script():
    proc = _cli("learn")
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
