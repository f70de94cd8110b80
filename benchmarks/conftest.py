"""Shared fixtures of the benchmarks (run with ``pytest benchmarks``; plain ``pytest`` skips them).

One core: the simulators are single-threaded Python/C; BLAS threads are
pinned to 1 so NumPy does not spread over the machine's cores. Pin the whole
run with ``taskset -c 0`` for stricter numbers.
"""

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import pytest

from reflexlite.protocol import learning_schedule


@pytest.fixture(scope="session")
def exp1_plan():
    """Experiment 1's learning stage, seed 0 (635 s)."""
    return learning_schedule(seed=0)


def run(benchmark, fn, rounds, **info):
    """Time ``fn`` over ``rounds`` rounds (one call each) and attach ``info`` to the JSON."""
    benchmark.extra_info.update(info)
    return benchmark.pedantic(fn, rounds=rounds, iterations=1, warmup_rounds=1)
