"""Test configuration: a deterministic hypothesis profile for CI.

Locally, hypothesis draws new examples on every run (and keeps failures in
``.hypothesis/``). Under CI (the ``CI`` environment variable set, as
``.ci/run`` is), the examples are derandomised, so a submission's CI result
does not depend on luck; run without ``CI`` to explore further.
"""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
