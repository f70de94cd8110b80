"""Progress of long work: simulate's reports, nested simulations, the command line's bar.
"""

import fcntl
import io
import os
import pty
import struct
import subprocess
import sys
import termios

import numpy as np
import pytest

from reflexlite import BodyModel, Schedule, simulate
from reflexlite.cli._progress import SimulationProgress
from reflexlite.simulation.simulate import reporting_progress

pd = pytest.importorskip("pandas")


def test_simulate_reports_each_segment_up_to_the_duration():
    calls = []
    schedule = Schedule.from_segments([(1.0, {}), (0.5, {"RQ": 2.0}), (2.0, {})])
    rec = simulate(BodyModel(), schedule, progress=lambda t, d: calls.append((t, d)))
    assert [t for t, _ in calls] == [1.0, 1.5, 3.5] and {d for _, d in calls} == {3.5}
    same = simulate(BodyModel(), schedule)
    np.testing.assert_array_equal(rec.sensor, same.sensor)  # reporting changes nothing


def test_reporting_progress_reaches_nested_simulations_and_ends_with_the_block():
    calls = []
    with reporting_progress(lambda t, d: calls.append(t)):
        simulate(BodyModel(), Schedule.constant(0.5))
        simulate(BodyModel(), Schedule.constant(0.25))
    simulate(BodyModel(), Schedule.constant(0.5))
    assert calls == [0.5, 0.25]


def test_progress_adds_up_successive_simulations_without_tqdm(monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_tqdm(name, *args, **kwargs):
        if name == "tqdm":
            raise ImportError("no tqdm")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_tqdm)
    stream = io.StringIO()
    bar = SimulationProgress(True, desc="exp", stream=stream)
    for t in (10.0, 20.0):  # a 20 s simulation, then a 4 s one
        bar(t, 20.0)
    bar(2.0, 4.0)
    bar(4.0, 4.0)
    assert bar.simulated == 24.0
    bar.close()
    text = stream.getvalue()
    assert text.startswith("\rexp:    10.0 of 20.0 simulated s") and text.endswith("\r\x1b[K")


def test_disabled_progress_writes_nothing():
    stream = io.StringIO()
    bar = SimulationProgress(False, stream=stream)
    bar(1.0, 2.0)
    bar.close()
    assert stream.getvalue() == "" and bar.simulated == 1.0


def _experiment_on_a_terminal(tmp_path, *extra):
    """Run ``experiment 1`` with stderr on a pseudo-terminal of 100 columns; return what it showed."""
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 30, 100, 0, 0))
    proc = subprocess.Popen([sys.executable, "-m", "reflexlite", "experiment", "1", "--no-figures", "--out",
                             str(tmp_path / "o"), *extra], stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    shown = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # the other end closed
            break
        if not chunk:
            break
        shown += chunk
    os.close(master)
    assert proc.wait(timeout=600) == 0
    return shown.decode("utf-8", "replace")


@pytest.mark.slow
def test_experiment_shows_simulated_time_on_a_terminal_only(tmp_path):
    shown = _experiment_on_a_terminal(tmp_path)
    assert "experiment 1:" in shown and "/655.0 simulated s" in shown
    assert _experiment_on_a_terminal(tmp_path, "--quiet") == ""
    piped = subprocess.run([sys.executable, "-m", "reflexlite", "experiment", "1", "--no-figures", "--out",
                            str(tmp_path / "o")], capture_output=True, text=True, timeout=600)
    assert piped.returncode == 0 and piped.stderr == ""
