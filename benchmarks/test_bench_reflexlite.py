"""reflexlite's benchmarks: right-hand side, learning stages, learner, reflex test, sweep, scaling, CSV.

Every benchmark stores what it simulated in ``extra_info`` (``simulated_s``,
``nfev``, ...) so that ``benchmarks/report.py`` can derive rates and ratios.
``default`` is the default path (``odeint``, issue 12); ``solve_ivp`` is the
default before issue 12 (DOP853 for Hill, LSODA through solve_ivp for
ECCEROBOT, rtol 1e-6, atol 1e-9), kept selectable and timed for comparison.
"""

import numpy as np
import pytest
from conftest import run

from reflexlite import HIP, Recording, load_recording
from reflexlite.experiments import ExperimentConfig, experiment_2, reflex_test
from reflexlite.learning import ConnectivityLearner
from reflexlite.model import BodyModel
from reflexlite.muscles import EccerobotParams
from reflexlite.protocol import ProtocolParams, learning_schedule
from reflexlite.simulation.simulate import simulate

METHODS = [None, "solve_ivp"]
SOLVE_IVP = {"hill": {"method": "DOP853", "rtol": 1e-6, "atol": 1e-9},
             "eccerobot": {"method": "LSODA", "rtol": 1e-6, "atol": 1e-9}}


def _label(method):
    return "default" if method is None else method


def _solver(method, muscle="hill"):
    return {} if method is None else SOLVE_IVP[muscle]


@pytest.mark.benchmark(group="right-hand side")
@pytest.mark.parametrize("case", ["hill relaxed", "hill one active", "eccerobot relaxed", "eccerobot one active"])
def test_rhs_call(benchmark, case):
    model = BodyModel(muscle=EccerobotParams()) if case.startswith("eccerobot") else BodyModel()
    a = np.zeros(8)
    if case.endswith("active"):
        a[0] = 2.0
    f, y = model.rhs(a), model.rest_state() + 0.01
    benchmark.extra_info.update(case=case, calls_per_round=1000)
    benchmark.pedantic(lambda: [f(0.0, y) for _ in range(1000)], rounds=20, iterations=1, warmup_rounds=2)


@pytest.mark.benchmark(group="learning stage")
@pytest.mark.parametrize("method", METHODS, ids=_label)
def test_exp1_learning_stage(benchmark, exp1_plan, method):
    model = BodyModel()
    rec = run(benchmark, lambda: simulate(model, exp1_plan.schedule, **_solver(method)), rounds=5,
              simulated_s=exp1_plan.schedule.duration, model="hill", method=_label(method))
    benchmark.extra_info["nfev"] = rec.metadata["solver"]["nfev"]
    benchmark.extra_info["samples"] = len(rec.time)


@pytest.mark.benchmark(group="learning stage")
@pytest.mark.parametrize("method", METHODS, ids=_label)
def test_exp3_learning_stage(benchmark, exp1_plan, method):
    model = BodyModel(muscle=EccerobotParams())
    rec = run(benchmark, lambda: simulate(model, exp1_plan.schedule, **_solver(method, "eccerobot")), rounds=3,
              simulated_s=exp1_plan.schedule.duration, model="eccerobot", method=_label(method))
    benchmark.extra_info["nfev"] = rec.metadata["solver"]["nfev"]


@pytest.fixture(scope="module")
def exp1_recording(exp1_plan):
    return simulate(BodyModel(), exp1_plan.schedule)


@pytest.mark.benchmark(group="learner")
def test_learner_exp1(benchmark, exp1_plan, exp1_recording):
    def fit():
        return ConnectivityLearner(threshold=0.05, max_lag=5).fit(exp1_recording, rest_until=exp1_plan.rest_until)

    benchmark.extra_info.update(samples=len(exp1_recording.time), motors=exp1_recording.motor.shape[1],
                                sensors=exp1_recording.sensor.shape[1])
    benchmark.pedantic(fit, rounds=30, iterations=1, warmup_rounds=2)


@pytest.mark.benchmark(group="reflex test")
@pytest.mark.parametrize("method", METHODS, ids=_label)
def test_reflex_test(benchmark, exp1_plan, exp1_recording, method):
    config = ExperimentConfig(method=None if method is None else "DOP853")  # DOP853 at its old rtol 1e-6
    model = config.model()
    learner = ConnectivityLearner(threshold=0.05, max_lag=5).fit(exp1_recording, rest_until=exp1_plan.rest_until)
    run(benchmark, lambda: reflex_test(model, learner, config), rounds=5, simulated_s=8.0, method=_label(method))


@pytest.mark.benchmark(group="experiment 2 sweep")
@pytest.mark.parametrize("method", METHODS, ids=_label)
def test_exp2_sweep(benchmark, method):
    ps, seeds = (0.0, 0.1, 0.2), (0, 1)

    def sweep():
        m = None if method is None else "DOP853"  # at its old tolerances (simulate.OTHER_TOLERANCES)
        return [experiment_2(s, p=p, test_reflexes=False, method=m).correct for p in ps for s in seeds]

    run(benchmark, sweep, rounds=2, runs=len(ps) * len(seeds), p=list(ps), seeds=list(seeds),
        simulated_s=len(ps) * len(seeds) * ProtocolParams().duration, method=_label(method))


# n_smt giving about 100, 300, 1000 and 3000 s of the SMT protocol (20 s noise + n * 20.5 s)
DURATIONS = {100: 4, 300: 14, 1000: 48, 3000: 146}


@pytest.mark.benchmark(group="scaling: duration")
@pytest.mark.parametrize("method", METHODS, ids=_label)
@pytest.mark.parametrize("target", sorted(DURATIONS))
def test_scaling_duration(benchmark, target, method):
    plan = learning_schedule(ProtocolParams(n_smt=DURATIONS[target]), seed=0)
    model = BodyModel()
    run(benchmark, lambda: simulate(model, plan.schedule, **_solver(method)), rounds=3 if target < 3000 else 2,
        simulated_s=plan.schedule.duration, target_s=target, method=_label(method))


@pytest.mark.benchmark(group="scaling: channels")
@pytest.mark.parametrize("extra", [(), ("kinematics", "external")], ids=["8 channels", "20 channels"])
def test_scaling_channels(benchmark, exp1_plan, extra):
    model = BodyModel()
    rec = run(benchmark, lambda: simulate(model, exp1_plan.schedule, extra=extra), rounds=3,
              simulated_s=exp1_plan.schedule.duration, extra=list(extra))
    benchmark.extra_info["channels"] = rec.sensor.shape[1]


@pytest.fixture(scope="module")
def big_csv(tmp_path_factory):
    rng = np.random.default_rng(0)
    n = 158_000
    rec = Recording(np.arange(n) / 20.0, rng.normal(size=(n, 4)), rng.normal(size=(n, 8)), HIP.motor_names, HIP.sensor_names)
    return rec.save(tmp_path_factory.mktemp("csv") / "rec.csv")


@pytest.mark.benchmark(group="csv reader")
@pytest.mark.parametrize("reader", ["load_recording", "strict reader", "np.loadtxt"])
def test_csv_reader(benchmark, big_csv, reader):
    from reflexlite.recording import csv as rio

    fn = {"load_recording": lambda: load_recording(big_csv), "strict reader": lambda: rio._read_csv_strict(big_csv),
          "np.loadtxt": lambda: np.loadtxt(big_csv, delimiter=",", skiprows=2)}[reader]
    benchmark.extra_info.update(rows=158_000, columns=13, reader=reader)
    benchmark.pedantic(fn, rounds=3, iterations=1, warmup_rounds=1)
