"""The package as a user meets it: one import, the version, ``python -m reflexlite``."""

import subprocess
import sys
from importlib.metadata import version

import pytest

import reflexlite as rl


def test_version_comes_from_the_package_metadata():
    assert rl.__version__ == version("reflexlite")


@pytest.mark.slow
def test_python_dash_m_runs_the_command_line():
    proc = subprocess.run([sys.executable, "-m", "reflexlite", "--version"], capture_output=True, text=True,
                          check=False)
    assert proc.returncode == 0
    assert proc.stdout.strip() == f"reflexlite {rl.__version__}"


def test_the_readme_needs_one_import():
    for name in ("experiment_1", "experiment_2", "experiment_3", "run_experiment", "ExperimentConfig",
                 "ProtocolParams", "learning_schedule", "ConnectivityLearner", "ReflexController",
                 "thesis_table", "simulate", "BodyModel", "Recording", "load_recording"):
        assert name in rl.__all__ and hasattr(rl, name), name
    assert sorted(rl.__all__) == sorted(set(rl.__all__))


def test_citation_names_the_same_version():
    # CITATION.cff cannot read the metadata: it must at least agree with it
    from pathlib import Path

    cff = Path(__file__).parent.parent / "CITATION.cff"
    lines = [line for line in cff.read_text().splitlines() if line.startswith("version:")]
    assert lines == [f"version: {rl.__version__}"]
