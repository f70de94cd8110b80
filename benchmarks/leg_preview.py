"""The six-muscle leg's learning stage, integrated limb by limb: a baseline for phase 2 of issue 13.

Not the package's simulator (that is phase 2's work): a minimal driver over
:meth:`reflexlite.bodies.limb.Limb.rhs` with the Hill muscles' kernels and
:func:`scipy.integrate.odeint` (LSODA, the simulator's default, rtol 1e-7,
atol 1e-8), sampling at 20 Hz with :func:`reflexlite.simulation.simulate`'s convention
(a sample holds the state at its time and the force read with the command in
effect just before it). Two ways:

- ``per limb``: each leg integrated on its own, restarted only where *its*
  muscles' commands change: a quiet leg runs through the other leg's twitches
  in long steps;
- ``joint``: both legs as one state, restarted at every switch (what
  :func:`reflexlite.simulation.simulate` does for the hip today).

It times both against the MuJoCo leg (:mod:`mujoco_leg`) in the same run,
runs the thesis's learner on the recording and compares the learned table
with the body's prediction::

    python benchmarks/leg_preview.py [--seed 0] [--n-smt 60] [--rounds 3]
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np
from scipy.integrate import odeint

from reflexlite.bodies import leg_body
from reflexlite.expected import bound_laws, linearize, predict, relaxed_forces
from reflexlite.learning import ConnectivityLearner
from reflexlite.model.ode import limb_rhs
from reflexlite.muscles import HillParams
from reflexlite.recording.record import Recording

RTOL, ATOL, RATE = 1e-7, 1e-8, 20.0


class _Limb:
    """One limb's laws, state layout and right-hand side for given activations."""

    def __init__(self, body, side, muscle):
        self.limb = body.limb(side)
        self.laws = bound_laws(self.limb, body.gravity, muscle)
        self.gravity = body.gravity
        n = self.limb.chain.n_joints
        q = linearize(self.limb, body.gravity, relaxed_forces(self.laws)).q
        self.y0, self.offsets = list(q) + [0.0] * n, []
        for law in self.laws:
            self.offsets.append(len(self.y0))
            self.y0 += list(law.initial_state())
        self.y0 = np.array(self.y0)

    def rhs(self, activation):
        kernels = [law.kernel(a, off) for law, a, off in zip(self.laws, activation, self.offsets)]
        return limb_rhs(self.limb, self.gravity, kernels, len(self.y0))


def _integrate(f, y, a, b, t_samples):
    times = np.concatenate([[a], t_samples, [b]])
    sol, info = odeint(f, y, times, tfirst=True, rtol=RTOL, atol=ATOL, full_output=True, mxstep=1_000_000)
    return sol[1:-1], sol[-1], int(info["nfe"][-1])


def simulate_leg(plan, body=None, muscle="hill", how="per limb"):
    """Recording of ``plan`` (:class:`leg_protocol.LegPlan`), the solver's evaluations and the wall time."""
    body = leg_body() if body is None else body
    limbs = [_Limb(body, side, muscle) for side in body.sides]
    cols = [[plan.actuators.index(side + m) for m in L.limb.all_names] for side, L in zip(body.sides, limbs)]
    t = np.arange(round(plan.duration * RATE) + 1) / RATE
    states = [np.empty((len(t), len(L.y0))) for L in limbs]
    nfev = 0
    start = time.perf_counter()
    groups = [[k] for k in range(len(limbs))] if how == "per limb" else [list(range(len(limbs)))]
    for group in groups:
        used = sorted(c for k in group for c in cols[k])
        levels = plan.levels[:, used]
        keep = np.append(True, np.any(levels[1:] != levels[:-1], axis=1))  # restart only where these change
        bounds = np.append(plan.breaks[:-1][keep], plan.duration)
        rows = plan.levels[keep]
        sizes = [len(limbs[k].y0) for k in group]
        y = np.concatenate([limbs[k].y0 for k in group])
        for k in group:
            states[k][0] = limbs[k].y0
        for (a, b), row in zip(itertools.pairwise(bounds), rows):
            fs = [limbs[k].rhs(row[cols[k]]) for k in group]
            if len(fs) == 1:
                f = fs[0]
            else:
                cuts = np.cumsum([0, *sizes])

                def f(tt, yy, fs=fs, cuts=cuts):
                    return [x for g, lo, hi in zip(fs, cuts, cuts[1:]) for x in g(tt, yy[lo:hi])]
            pick = (t > a + 1e-9) & (t <= b + 1e-9)
            ys, y, n = _integrate(f, y, a, b, t[pick])
            nfev += n
            lo = 0
            for k, size in zip(group, sizes):
                states[k][pick] = ys[:, lo:lo + size]
                lo += size
    wall = time.perf_counter() - start
    # a sample is read with the command in effect just before it (sample 0: the first command)
    read_with = plan.level_at(np.maximum(t - 1e-9, 0.0))
    forces, lengths = [], []
    for side, L, ys, c in zip(body.sides, limbs, states, cols):
        n = L.limb.chain.n_joints
        q, w = ys[:, :n].T, ys[:, n:2 * n].T
        length, speed = L.limb.lengths(q), L.limb.lengthening_speeds(q, w)
        for m, law, off, col in zip(L.limb.all_names, L.laws, L.offsets, c):
            if m in L.limb.muscle_names:
                forces.append(law.force(read_with[:, col], length[m], speed[m], ys.T, off))
                lengths.append(length[m])
    legs = body.leg_actuators()
    motor = plan.level_at(np.minimum(t, plan.duration))[:, [plan.actuators.index(a) for a in legs]]
    rec = Recording(t, motor, np.column_stack(forces + lengths), tuple("M_" + a for a in legs),
                    tuple("F_" + a for a in legs) + tuple("L_" + a for a in legs), {"generator": "leg_preview"})
    return rec, nfev, wall


def main(argv=None):
    """Run the preview from the command line (``--help`` lists the options)."""
    import mujoco_leg
    from leg_protocol import learning_plan

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--n-smt", type=int, default=60)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--muscle", default="hill", choices=["hill", "eccerobot"])
    args = parser.parse_args(argv)
    body = leg_body()
    plan = learning_plan(body, args.seed, n_smt=args.n_smt)
    walls = {"per limb": [], "joint": [], "mujoco": []}
    for _ in range(args.rounds):  # interleaved; best of the rounds
        for how in ("per limb", "joint"):
            rec, nfev, wall = simulate_leg(plan, body, args.muscle, how=how)
            walls[how].append((wall, nfev, rec))
        walls["mujoco"].append((mujoco_leg.run(plan, body, HillParams())[1], 0, None))
    mj = min(w for w, _, _ in walls["mujoco"])
    print(f"{plan.duration:g} s simulated; MuJoCo leg {1e3 * mj / plan.duration:.2f} ms per simulated s")
    prediction = predict(body, args.muscle)
    cols = prediction.length_columns()
    same = prediction.same_limb[:, cols]
    for how in ("per limb", "joint"):
        wall, nfev, rec = min(walls[how], key=lambda x: x[0])
        learner = ConnectivityLearner(threshold=0.05, max_lag=5).fit(rec, rest_until=plan.rest_until)
        inertial = int(np.sum((np.sign(learner.Q_[:, cols]) != prediction.short_pulse[:, cols]) & same))
        at_lags = predict(body, args.muscle, lag=learner.best_lag_).compare(learner.Q_)
        print(f"{how:>8}: {1e3 * wall / plan.duration:.2f} ms per simulated s ({wall / mj:.2f}x MuJoCo), "
              f"{nfev} evaluations; learned vs predicted: {prediction.compare(learner.Q_)}; "
              f"at the learner's own lags: {at_lags}; "
              f"learned vs short-pulse signs: {inertial} of {int(same.sum())} same-leg length entries differ")


if __name__ == "__main__":
    main()
