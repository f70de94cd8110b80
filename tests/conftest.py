"""Test configuration: a deterministic hypothesis profile for CI, and the browser tests on request.

Locally, hypothesis draws new examples on every run (and keeps failures in
``.hypothesis/``). Under CI (the ``CI`` environment variable set, as
``.ci/run`` is), the examples are derandomised, so a submission's CI result
does not depend on luck; run without ``CI`` to explore further.
"""

import os

import pytest
from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")


def pytest_collection_modifyitems(config, items):
    """Leave the browser tests out unless ``-m`` asks for them (they need a built book and Chromium).

    So ``pytest`` and ``pytest -m "not slow"`` (the inner loop) run the same
    tests but the slow ones, and ``pytest -m browser`` runs the browser tests.
    """
    if "browser" in (config.getoption("markexpr") or ""):
        return
    browser = [item for item in items if item.get_closest_marker("browser")]
    if browser:
        config.hook.pytest_deselected(items=browser)
        items[:] = [item for item in items if not item.get_closest_marker("browser")]


@pytest.fixture(scope="session")
def short_recording(tmp_path_factory):
    """A folder with a short learning stage (8 twitches, Hill muscles) as rec.npz and rec.csv."""
    from reflexlite import BodyModel, simulate
    from reflexlite.protocol import ProtocolParams, learning_schedule

    plan = learning_schedule(ProtocolParams(n_smt=8, smt_wait=10.0), seed=3)
    rec = simulate(BodyModel(), plan.schedule)
    folder = tmp_path_factory.mktemp("rec")
    rec.save(folder / "rec.npz")
    rec.save(folder / "rec.csv")
    return folder
