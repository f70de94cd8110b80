"""A progress bar of simulated time on stderr, for the command line.

:class:`SimulationProgress` is a ``progress(t, duration)`` callback for
:func:`reflexlite.simulation.simulate.simulate` (or
:func:`~reflexlite.simulation.simulate.reporting_progress`): it adds up the simulated
seconds of successive simulations (an experiment's learning stage, then its
reflex tests) and shows them with tqdm when tqdm is installed, else as one
line that rewrites itself. It shows nothing unless enabled (the command line
enables it only when stderr is a terminal and ``--quiet`` is not given).
"""

from __future__ import annotations

import sys
import time


class _Line:
    """The bar without tqdm: one line, rewritten at most every ``interval`` seconds."""

    def __init__(self, stream, desc, interval=0.2):
        self.stream, self.desc, self.interval = stream, desc, interval
        self.n, self.total, self._shown = 0.0, 0.0, 0.0

    def update(self, n, total):
        self.n, self.total = n, total
        now = time.monotonic()
        if now - self._shown >= self.interval:
            self._shown = now
            share = 100.0 * n / total if total else 0.0
            self.stream.write(f"\r{self.desc}: {n:7.1f} of {total:.1f} simulated s ({share:3.0f} %)")
            self.stream.flush()

    def close(self):
        if self._shown:
            self.stream.write("\r\x1b[K")
            self.stream.flush()


class _Tqdm:
    def __init__(self, stream, desc):
        from tqdm import tqdm

        self._make = lambda total: tqdm(
            total=total, desc=desc, file=stream, leave=False, dynamic_ncols=True,
            bar_format="{desc}: {bar} {n:.1f}/{total:.1f} simulated s [{elapsed}<{remaining}]")
        self.bar = None

    def update(self, n, total):
        if self.bar is None:  # made at the first report, when the total is known
            self.bar = self._make(total)
        elif total != self.bar.total:
            self.bar.total = total
            self.bar.refresh()
        self.bar.update(n - self.bar.n)

    def close(self):
        if self.bar is not None:
            self.bar.close()


class SimulationProgress:
    """``progress(t, duration)`` callback showing the simulated seconds of successive simulations.

    Parameters
    ----------
    enabled : bool
        Show anything at all.
    desc : str
        Label before the bar.
    stream : file, optional
        Default ``sys.stderr``.
    """

    def __init__(self, enabled, desc="simulating", stream=None):
        self.enabled = bool(enabled)
        self.done = 0.0  # seconds of the simulations finished before the current one
        self._t, self._duration = 0.0, None
        self._bar = None
        if self.enabled:
            stream = sys.stderr if stream is None else stream
            try:
                self._bar = _Tqdm(stream, desc)
            except ImportError:
                self._bar = _Line(stream, desc)

    def __call__(self, t, duration):
        if self._duration is None or duration != self._duration or t <= self._t:  # a new simulation
            self.done += 0.0 if self._duration is None else self._duration
            self._duration = duration
        self._t = t
        if self._bar is not None:
            self._bar.update(self.done + t, self.done + duration)

    @property
    def simulated(self):
        """Simulated seconds reported so far."""
        return self.done + self._t

    def close(self):
        """Remove the bar (before the results are printed)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
