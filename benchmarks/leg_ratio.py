"""Issue 13's performance bar: the six-muscle, four-joint leg's learning stage against the MuJoCo leg.

For each round, interleaved (so that load on a shared machine hits both
alike), this script times:

- reflexlite: :func:`reflexlite.simulation.simulate` of :class:`reflexlite.model.BodyModel`
  on :func:`reflexlite.bodies.leg_body` (Hill muscles, the default path:
  odeint, limb by limb) under the learning stage of ``experiment 1 --body
  leg`` (:func:`reflexlite.protocol.learning_schedule` with the leg's names,
  90 twitches: 7.5 per leg muscle, as in the thesis), the call alone (model
  built beforehand);
- the MuJoCo leg (:mod:`mujoco_leg`, 1 ms steps) on the same schedule, its
  stepping loop alone (imports and model building not counted, which
  favours the peer).

Both per simulated second; the best and the median of the rounds. The bar:
reflexlite at most 1x the MuJoCo leg's wall time per simulated second.

Usage::

    python benchmarks/leg_ratio.py [--rounds 5] [--seed 0]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))


def main(argv=None):
    """Time both, interleaved, and print the ratio (module docstring)."""
    import mujoco_leg

    from reflexlite import simulate
    from reflexlite.bodies import leg_body
    from reflexlite.experiments import TWITCHES_PER_MUSCLE
    from reflexlite.model import BodyModel
    from reflexlite.protocol import ProtocolParams, learning_schedule

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    body = leg_body()
    model = BodyModel(body)
    protocol = replace(ProtocolParams(), n_smt=round(TWITCHES_PER_MUSCLE * len(model.names.leg)))
    plan = learning_schedule(protocol, args.seed, names=model.names)
    duration = plan.schedule.duration
    ours, peer = [], []
    for _ in range(args.rounds):
        start = time.perf_counter()
        rec = simulate(model, plan.schedule)
        ours.append(time.perf_counter() - start)
        peer.append(mujoco_leg.run(plan.schedule, body)[1])
    ours_ms, peer_ms = 1e3 * np.array(ours) / duration, 1e3 * np.array(peer) / duration
    print(f"load average {os.getloadavg()[0]:.2f}; {duration:g} simulated s, {rec.metadata['solver']['nfev']:,} "
          f"right-hand-side evaluations")
    print(f"reflexlite leg: {ours_ms.min():.2f} ms per simulated s (median {np.median(ours_ms):.2f})")
    print(f"MuJoCo leg:     {peer_ms.min():.2f} ms per simulated s (median {np.median(peer_ms):.2f})")
    print(f"ratio reflexlite / MuJoCo: best {ours_ms.min() / peer_ms.min():.3f}x, "
          f"median {np.median(ours_ms) / np.median(peer_ms):.3f}x")


if __name__ == "__main__":
    main()
