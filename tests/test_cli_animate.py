"""The ``animate`` subcommand and ``experiment --format/--dpi``: files written, one-line errors with exit 2."""

import numpy as np
import pytest
from PIL import Image

from reflexlite import BodyModel, Schedule, simulate
from reflexlite.cli import main
from reflexlite.figures import player


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    folder = tmp_path_factory.mktemp("anim")
    schedule = Schedule.from_segments([(0.5, {}), (0.5, {"RQ": 2.0}), (2.0, {})])
    rec = simulate(BodyModel(), schedule, extra=("kinematics",))
    rec.save(folder / "twitch.npz")
    rec.select(sensors=["F_RQ", "F_RB"]).save(folder / "no_angles.npz")
    rec.save(folder / "twitch.csv")  # no metadata: the default body, with a warning
    return folder


@pytest.mark.slow
def test_animate_writes_a_gif_with_the_requested_frames(recordings, tmp_path, capsys):
    out = tmp_path / "twitch.gif"
    argv = ["animate", str(recordings / "twitch.npz"), "--out", str(out), "--start", "0.5", "--stop", "2.5",
            "--fps", "5", "--dpi", "30"]
    assert main(argv) == 0
    assert "wrote" in capsys.readouterr().out
    with Image.open(out) as gif:
        assert gif.n_frames == 11 and gif.info["duration"] == 200


@pytest.mark.slow
def test_animate_html_and_matrix(recordings, tmp_path):
    out = tmp_path / "twitch.html"
    assert main(["animate", str(recordings / "twitch.npz"), "--out", str(out), "--fps", "2", "--dpi", "30",
                 "--matrix", "--rest-until", "0.5"]) == 0
    page = out.read_text()
    assert page.count("data:image/png;base64") == 7 and "http" not in page


@pytest.mark.slow
def test_animate_csv_warns_about_the_default_body(recordings, tmp_path, capsys):
    out = tmp_path / "csv.gif"
    assert main(["animate", str(recordings / "twitch.csv"), "--out", str(out), "--fps", "1", "--dpi", "20"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("reflexlite: warning:") and "BodyParams()" in err[0]


def test_animate_bad_input_one_line_exit_2_nothing_written(recordings, tmp_path, capsys, monkeypatch):
    rec = str(recordings / "twitch.npz")
    monkeypatch.setattr(player, "mp4_available", lambda: False)
    cases = {
        "missing recording": (["animate", str(tmp_path / "nope.npz"), "--out", str(tmp_path / "a.gif")],
                              "does not exist"),
        "unknown suffix": (["animate", rec, "--out", str(tmp_path / "a.avi")], "suffix"),
        "mp4 without ffmpeg": (["animate", rec, "--out", str(tmp_path / "a.mp4")], "ffmpeg"),
        "missing directory": (["animate", rec, "--out", str(tmp_path / "no" / "a.gif")], "does not exist"),
        "out is a directory": (["animate", rec, "--out", str(tmp_path)], "suffix"),
        "stop before start": (["animate", rec, "--out", str(tmp_path / "a.gif"), "--start", "2", "--stop", "1"],
                              "before stop"),
        "zero fps": (["animate", rec, "--out", str(tmp_path / "a.gif"), "--fps", "0"], "positive"),
        "negative speed": (["animate", rec, "--out", str(tmp_path / "a.gif"), "--speed", "-1"], "positive"),
        "too many frames": (["animate", rec, "--out", str(tmp_path / "a.gif"), "--fps", "1000"], "at most"),
        "no angles": (["animate", str(recordings / "no_angles.npz"), "--out", str(tmp_path / "a.gif")],
                      "extra=('kinematics',)"),
        "nan start": (["animate", rec, "--out", str(tmp_path / "a.gif"), "--start", "nan"], "finite"),
    }
    for label, (argv, needle) in cases.items():
        code = main(argv)
        captured = capsys.readouterr()
        lines = captured.err.strip().splitlines()
        assert code == 2, label
        assert len(lines) == 1 and lines[0].startswith("reflexlite: error:"), (label, captured.err)
        assert needle in lines[0], (label, lines[0])
    assert not list(tmp_path.iterdir())  # nothing written, not even a temporary file


@pytest.mark.slow
def test_experiment_figure_formats_and_dpi(tmp_path):
    out = tmp_path / "e1"
    assert main(["experiment", "1", "--out", str(out), "--format", "svg,pdf,png", "--dpi", "50"]) == 0
    for stem in ("motor_activity", "connectivity", "reflex_test"):
        assert (out / f"{stem}.svg").read_text().lstrip().startswith(("<?xml", "<svg"))
        assert (out / f"{stem}.pdf").read_bytes().startswith(b"%PDF")
        with Image.open(out / f"{stem}.png") as png:
            fig_inches = np.array(png.size) / 50
            assert png.format == "PNG" and np.all(fig_inches > 3) and np.all(fig_inches < 20)
            assert png.info["dpi"] == pytest.approx((50, 50), abs=0.05)  # stored as pixels per metre
    assert not list(out.glob(".*"))


def test_experiment_bad_format_or_dpi(tmp_path, capsys):
    for argv in (["--format", "png,gif"], ["--format", ""], ["--dpi", "0"], ["--dpi", "x"]):
        assert main(["experiment", "1", "--out", str(tmp_path / "x"), *argv]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("reflexlite: error:")
    assert not (tmp_path / "x").exists()
