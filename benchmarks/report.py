"""Turn pytest-benchmark JSON into a markdown table.

    python benchmarks/report.py benchmarks/results.json [-o benchmarks/results.md]

Columns: the median wall time, simulated seconds per wall second where the
benchmark simulates, and for the learning stages the wall time per simulated
second relative to the MuJoCo peer *of the same run*. Below the table, the
slope of log(median) against log(simulated duration) per method (1 = linear).
"""

from __future__ import annotations

import argparse
import json
import math
import sys


def _median(bench):
    return bench["stats"]["median"]


def _fit_slope(points):
    """Least-squares slope of log y against log x."""
    xs = [math.log(x) for x, _ in points]
    ys = [math.log(y) for _, y in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx


def report(data):
    benches = data["benchmarks"]
    peer = next((b for b in benches if b["name"].startswith("test_exp1_mujoco_peer")), None)
    peer_rate = _median(peer) / peer["extra_info"]["simulated_s"] if peer else None
    lines = [
        f"Machine: {data.get('machine_info', {}).get('cpu', {}).get('brand_raw', '?')}, "
        f"Python {data.get('machine_info', {}).get('python_version', '?')}; {data.get('datetime', '')}",
        "",
        "| group | benchmark | median (s) | rounds | simulated s / wall s | wall per sim. s vs MuJoCo peer |",
        "|---|---|---:|---:|---:|---:|",
    ]
    for b in benches:
        med, info = _median(b), b.get("extra_info", {})
        sim = info.get("simulated_s")
        rate = f"{sim / med:,.0f}" if sim else ""
        ratio = ""
        if peer_rate and sim and b["group"] == "learning stage":
            ratio = f"{(med / sim) / peer_rate:.3f}x"
        lines.append(f"| {b['group']} | `{b['name']}` | {med:.4f} | {b['stats']['rounds']} | {rate} | {ratio} |")
    by_method = {}
    for b in benches:
        if b["group"] == "scaling: duration":
            info = b["extra_info"]
            by_method.setdefault(info.get("method", "default"), []).append((info["simulated_s"], _median(b)))
    if by_method:
        lines += ["", "Scaling with simulated duration (log-log fit of the median wall time):", ""]
        for method, pts in sorted(by_method.items()):
            pts.sort()
            lines.append(f"- `{method}`: slope {_fit_slope(pts):.3f} over "
                         + ", ".join(f"{x:.0f} s: {y:.3f} s" for x, y in pts))
    if peer:
        info = peer["extra_info"]
        lines += ["", f"MuJoCo peer ({info.get('method', '')}): stepping loop alone "
                  f"{info.get('stepping_loop_s', float('nan')):.3f} s; Hill sign pattern recovered by the learner "
                  f"from its recording: {info.get('hill_signs_recovered')}", ""]
        if "learner_Q" in info:
            lines.append("| Q | " + " | ".join(info["sensors"]) + " |")
            lines.append("|---" * (len(info["sensors"]) + 1) + "|")
            for m, row in zip(info["motors"], info["learner_Q"]):
                lines.append(f"| {m} | " + " | ".join(f"{x:+.3f}" if x else "0" for x in row) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("json", help="pytest-benchmark JSON (--benchmark-json)")
    parser.add_argument("-o", "--output", help="write the markdown here (default: stdout)")
    args = parser.parse_args(argv)
    with open(args.json) as fh:
        text = report(json.load(fh))
    if args.output:
        with open(args.output, "w") as fh:
            fh.write(text)
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
