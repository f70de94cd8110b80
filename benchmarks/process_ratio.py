"""Whole-process wall time of ``reflexlite experiment N`` per simulated second, against the MuJoCo peer.

The bar of issue 12: ``reflexlite experiment 1`` (and 3) at most 0.25x the
MuJoCo peer's wall time per simulated second, measured as the whole process
minus its imports, in one run. For each round this script times, in turn:

- ``python -c "import ..."`` of every module the command imports (the
  interpreter's start-up and the imports);
- ``reflexlite experiment N --out DIR --no-figures`` (and, with
  ``--figures``, with its PNG figures), as a subprocess;
- the MuJoCo peer (:mod:`mujoco_peer`) stepping Experiment 1's learning
  schedule, in this process (its stepping loop only: the peer's imports and
  model building are not counted, which favours the peer).

The simulated seconds of a command are read from what it wrote (the time
spans of every ``.npz`` recording in ``DIR``), so the ratio follows the
protocol if the protocol changes. The best of the rounds of each is
reported; rounds interleave the candidates so that load on a shared machine
hits them alike.

With ``--compare DIR`` the same commands also run on another source tree
(``PYTHONPATH=DIR``, e.g. an unpacked older commit), interleaved with this
one, so that a before/after ratio comes from one run.

Usage::

    python benchmarks/process_ratio.py [--rounds 3] [--experiments 1,3] [--figures]
                                       [--compare DIR] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
# what the command imports before it starts work, without and with figures
IMPORTS = {False: "import reflexlite.cli, reflexlite.experiments.run",
           True: "import reflexlite.cli, reflexlite.experiments.run, reflexlite.figures"}


def _wall(cmd, pythonpath=None):
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    if pythonpath is not None:
        env["PYTHONPATH"] = str(pythonpath)
    start = time.perf_counter()
    # run outside any source tree: `python -m` and `-c` put the working directory first on sys.path
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, env=env, cwd=tempfile.gettempdir())
    return time.perf_counter() - start


def _simulated_seconds(folder):
    total = 0.0
    for path in sorted(Path(folder).glob("*.npz")):
        with np.load(path) as z:
            total += float(z["time"][-1] - z["time"][0])
    return total


def _peer_per_second():
    import mujoco_peer

    from reflexlite.protocol import learning_schedule

    plan = learning_schedule(seed=0)
    _, wall = mujoco_peer.run(plan.schedule)
    return wall / plan.schedule.duration


def main(argv=None):
    """Time the experiments as whole processes and print the ratios (``--help`` lists the options)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--experiments", default="1,3")
    parser.add_argument("--figures", action="store_true", help="also time the commands with their figures")
    parser.add_argument("--compare", type=Path, default=None, help="another source tree to time alongside")
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    experiments = [int(x) for x in args.experiments.split(",")]
    trees = [None] + ([args.compare] if args.compare is not None else [])
    variants = [(n, f, tree) for tree in trees for f in ([False, True] if args.figures else [False])
                for n in experiments]
    imports, peer = {(f, tree): [] for tree in trees for f in (False, True)}, []
    runs = {v: [] for v in variants}
    simulated = {}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.rounds):
            for figures, tree in {(f, tree) for _, f, tree in variants}:
                imports[(figures, tree)].append(_wall([sys.executable, "-c", IMPORTS[figures]], tree))
            for n, figures, tree in variants:
                out = Path(tmp) / f"e{n}{'f' if figures else ''}{'c' if tree else ''}"
                cmd = [sys.executable, "-m", "reflexlite.cli", "experiment", str(n), "--out", str(out)]
                runs[(n, figures, tree)].append(_wall(cmd + ([] if figures else ["--no-figures"]), tree))
                simulated[(n, tree)] = _simulated_seconds(out)
            peer.append(_peer_per_second())
    base = {k: min(v) for k, v in imports.items() if v}
    peer_s = min(peer)
    result = {"import_s": base[(False, None)], "peer_wall_per_simulated_s": peer_s, "rounds": args.rounds,
              "experiments": []}
    for (f, tree), v in imports.items():
        if v:
            print(f"imports{' with figures' if f else ''}{f' [{tree}]' if tree else ''} (interpreter start-up "
                  f"included): best {base[(f, tree)]:.3f} s of {', '.join(f'{x:.3f}' for x in v)}")
    print(f"MuJoCo peer: {peer_s * 1e3:.3f} ms of stepping per simulated second "
          f"(best of {', '.join(f'{x * 1e3:.3f}' for x in peer)})")
    for (n, figures, tree), walls in runs.items():
        net = min(walls) - base[(figures, tree)]
        ratio = net / simulated[(n, tree)] / peer_s
        # the same with medians of the rounds: less flattering to whoever got the quietest moment
        median_ratio = ((float(np.median(walls)) - float(np.median(imports[(figures, tree)])))
                        / simulated[(n, tree)] / float(np.median(peer)))
        label = f"experiment {n}" + (" with figures" if figures else " --no-figures") + (f" [{tree}]" if tree else "")
        print(f"{label}: whole process best {min(walls):.3f} s, minus imports {net:.3f} s for "
              f"{simulated[(n, tree)]:g} simulated s: {ratio:.3f}x the peer per simulated second "
              f"(medians: {median_ratio:.3f}x; rounds: {', '.join(f'{w:.3f}' for w in walls)})")
        result["experiments"].append({"experiment": n, "figures": figures, "tree": str(tree) if tree else None,
                                      "walls_s": walls, "net_s": net, "simulated_s": simulated[(n, tree)],
                                      "ratio_to_peer": ratio, "median_ratio_to_peer": median_ratio})
    if args.json is not None:
        args.json.write_text(json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
