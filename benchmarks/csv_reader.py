"""Speed of the strict CSV reader against :func:`numpy.loadtxt` (issue 12).

Writes a recording of ``--rows`` samples (4 motors, 8 sensors: the
thesis's channels, random values written with ``repr``) as CSV and times,
best of ``--rounds``: :func:`reflexlite.recording.record.load_recording`, its line-by-line
strict reader alone (what every file went through before issue 12), and a
bare ``np.loadtxt`` of the same file.

Usage: ``python benchmarks/csv_reader.py [--rows 158000] [--rounds 5]``
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from reflexlite import HIP, Recording, load_recording
from reflexlite.recording import csv as rio


def _best(fn, rounds):
    walls = []
    for _ in range(rounds):
        start = time.perf_counter()
        fn()
        walls.append(time.perf_counter() - start)
    return min(walls)


def main(argv=None):
    """Time the strict CSV reader against ``np.loadtxt`` on a synthetic recording."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=158_000)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    n = args.rows
    rec = Recording(np.arange(n) / 20.0, rng.normal(size=(n, 4)), rng.normal(size=(n, 8)), HIP.motor_names, HIP.sensor_names)
    with tempfile.TemporaryDirectory() as tmp:
        path = rec.save(Path(tmp) / "rec.csv")
        back = load_recording(path)
        assert np.array_equal(back.sensor, rec.sensor) and np.array_equal(back.time, rec.time)
        fast = _best(lambda: load_recording(path), args.rounds)
        strict = _best(lambda: rio._read_csv_strict(path), args.rounds)
        bare = _best(lambda: np.loadtxt(path, delimiter=",", skiprows=2), args.rounds)  # comment line, header
    print(f"{n} rows x 13 columns:")
    print(f"  load_recording       {fast:.3f} s  ({fast / bare:.2f}x np.loadtxt)")
    print(f"  strict reader alone  {strict:.3f} s  ({strict / bare:.2f}x np.loadtxt; the reader before issue 12)")
    print(f"  np.loadtxt           {bare:.3f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
