"""``reflexlite learn``: the fit of any recording, its rule choice and JSON record, outputs that never
destroy a file, and no silent wrong answer.
"""

import errno
import json
import os
import stat
import time
from pathlib import Path

import numpy as np
import pytest

from reflexlite import BodyModel, Recording, load_recording, simulate
from reflexlite._atomic import OutputError, write_text_atomic
from reflexlite.cli import main
from reflexlite.learning import ConnectivityLearner
from reflexlite.protocol import ProtocolParams, learning_schedule

COUNTEREXAMPLE = Path(__file__).parent / "data" / "mujoco_hip_after_seed0.csv"


@pytest.fixture(scope="module")
def hill_recording(tmp_path_factory):
    plan = learning_schedule(ProtocolParams(n_smt=8, smt_wait=10.0), seed=3)
    path = tmp_path_factory.mktemp("rec") / "hill.npz"
    simulate(BodyModel(), plan.schedule).save(path)
    return path


def test_json_over_the_input_is_refused_and_the_input_kept(short_recording, tmp_path, capsys):
    src = tmp_path / "r.csv"
    src.write_bytes((short_recording / "rec.csv").read_bytes())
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


def test_json_through_a_symlink_keeps_the_link_and_the_mode(short_recording, tmp_path):
    target = tmp_path / "real.json"
    target.write_text("{}")
    os.chmod(target, 0o600)
    os.symlink(target, tmp_path / "latest.json")
    assert main(["learn", str(short_recording / "rec.npz"), "--json", str(tmp_path / "latest.json")]) == 0
    assert (tmp_path / "latest.json").is_symlink()  # the link stays, its target has the new content
    assert "Q" in json.loads(target.read_text())
    assert stat.S_IMODE(target.stat().st_mode) == 0o600
    assert sorted(os.listdir(tmp_path)) == ["latest.json", "real.json"]  # no temporary left


def test_json_to_a_device_or_fifo_is_refused(short_recording, tmp_path, capsys):
    before = os.stat("/dev/null")
    assert main(["learn", str(short_recording / "rec.npz"), "--json", "/dev/null"]) == 2
    after = os.stat("/dev/null")
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev and after.st_ino == before.st_ino
    os.mkfifo(tmp_path / "pipe")
    assert main(["learn", str(short_recording / "rec.npz"), "--json", str(tmp_path / "pipe")]) == 2
    assert stat.S_ISFIFO(os.stat(tmp_path / "pipe").st_mode)
    assert "FIFO" in capsys.readouterr().err.splitlines()[-1]


def test_json_dash_writes_standard_output(short_recording, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["learn", str(short_recording / "rec.npz"), "--json", "-"]) == 0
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


def test_output_failure_exits_3(short_recording, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(os, "fsync", lambda fd: (_ for _ in ()).throw(OSError(errno.EIO, "I/O error")))
    assert main(["learn", str(short_recording / "rec.npz"), "--json", str(tmp_path / "c.json")]) == 3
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


def test_animate_never_writes_over_its_recording(short_recording, tmp_path, capsys):
    src = tmp_path / "r.npz"
    src.write_bytes((short_recording / "rec.npz").read_bytes())
    os.symlink(src, tmp_path / "movie.gif")
    assert main(["animate", str(src), "--out", str(tmp_path / "movie.gif")]) == 2
    assert "refusing to overwrite" in capsys.readouterr().err
    assert load_recording(src).n_samples > 0


def test_sensors_and_motors_select_columns(short_recording, tmp_path):
    argv = ["learn", str(short_recording / "rec.csv"), "--motors", "M_RQ,M_RB", "--sensors", "L_RQ,L_RB,F_RQ"]
    assert main([*argv, "--json", str(tmp_path / "c.json")]) == 0
    got = json.loads((tmp_path / "c.json").read_text())
    rec = load_recording(short_recording / "rec.csv").select(motors=["M_RQ", "M_RB"], sensors=["L_RQ", "L_RB", "F_RQ"])
    want = ConnectivityLearner().fit(rec)
    assert got["motors"] == ["M_RQ", "M_RB"] and got["sensors"] == ["L_RQ", "L_RB", "F_RQ"]
    assert got["Q"] == want.Q_.tolist()


def test_sample_rate_rescales_time_in_samples(short_recording, tmp_path):
    rec = load_recording(short_recording / "rec.npz")
    np.savez(tmp_path / "steps.npz", time=np.arange(rec.n_samples), motor=rec.motor, sensor=rec.sensor,
             motor_names=np.array(rec.motor_names), sensor_names=np.array(rec.sensor_names))
    assert main(["learn", str(tmp_path / "steps.npz")]) == 2  # without it: an error, not false connections
    assert main(["learn", str(tmp_path / "steps.npz"), "--sample-rate", "20", "--json", str(tmp_path / "a.json")]) == 0
    assert main(["learn", str(short_recording / "rec.npz"), "--json", str(tmp_path / "b.json")]) == 0
    a, b = (json.loads((tmp_path / n).read_text()) for n in ("a.json", "b.json"))
    assert a["A"] == b["A"] and np.allclose(a["Q"], b["Q"], rtol=1e-9)


def test_fit_warns_when_time_is_not_in_seconds(short_recording):
    rec = load_recording(short_recording / "rec.npz")
    ms = Recording(rec.time * 1000.0, rec.motor, rec.sensor, rec.motor_names, rec.sensor_names)
    with pytest.warns(RuntimeWarning, match="time does not look like seconds"):
        ConnectivityLearner().fit(ms, rest_until=20000.0)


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
