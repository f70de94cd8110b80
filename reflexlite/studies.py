"""Many-seed studies: the measurements behind the book's claims, one small record per run.

:func:`outcome` runs one experiment (learning stage, connectivity check,
reflex tests) and boils it down to a JSON-ready dict: the learned and
expected sign matrices, the noise bands, the twitch responses of Figures 6
and 7 for both legs, and per reflex test the commands and their force parts.
:func:`gain_scan` runs one learning stage and the reflex test at several
gains; :func:`rule_comparison` one learning stage and every learning rule on
it, :func:`first_reflexes` each rule's first reflex command. :func:`run_study`
runs any of them over many configurations and seeds on a local process pool
(the sweep's engines) and keeps every record in a cache directory (a sweep
store), so that the book's pages (and a rebuild) share the runs.

Every record depends only on its configuration and seed (and the code):
identical whatever process computed it.
"""

from __future__ import annotations

import hashlib
import json
import warnings
from dataclasses import replace

import numpy as np

from . import __version__
from . import _validate as check
from .channels import HIP
from .expected import check_connectivity
from .experiment_config import ExperimentConfig
from .experiments import reflex_test, run_experiment
from .protocol import learning_schedule, reflex_stimulus
from .simulate import simulate
from .stats import mean_interval, wilson_interval
from .sweep.engines import available_cores, run_all
from .sweep.grid import code_fingerprint
from .sweep.store import JsonStore


def twitch_response(recording, twitches, muscle, *, force_window=4.0, length_window=1.0, names=HIP):
    """Figures 6 and 7 in numbers: the first twitch of ``muscle`` and its antagonist's response.

    Parameters
    ----------
    recording : Recording
        The learning stage.
    twitches : sequence of (float, str)
        The twitch log (``ProtocolPlan.twitches``).
    muscle : str
        ``"RQ"``, ``"RB"``, ``"LQ"`` or ``"LB"``.
    force_window, length_window : float
        Seconds from the twitch's start over which forces and lengths are read.
    names : Channels, default HIP
        The body's channel names (``model.names``): the channels and the antagonist.

    Returns
    -------
    dict or None
        ``own_force`` and ``antagonist_force``: force ranges (N) of the
        twitching muscle and its antagonist; ``shorten_cm``: the twitching
        muscle's largest length change (negative: shortening) and
        ``lengthen_cm``: the antagonist's largest, from their values at the
        twitch's start. None if ``muscle`` never twitched.
    """
    start = next((t for t, m in twitches if m == muscle), None)
    if start is None:
        return None
    other = names.antagonist[muscle]

    def window(seconds):
        return (recording.time >= start) & (recording.time < start + seconds)

    wf, wl = window(force_window), window(length_window)
    k = int(np.flatnonzero(wl)[0])
    own, anta = recording.channel(names.length(muscle)), recording.channel(names.length(other))
    return {
        "own_force": float(np.ptp(recording.channel(names.force(muscle))[wf])),
        "antagonist_force": float(np.ptp(recording.channel(names.force(other))[wf])),
        "shorten_cm": float(100 * (own[wl] - own[k]).min()),
        "lengthen_cm": float(100 * (anta[wl] - anta[k]).max()),
    }


def _reflex_record(test, model, config):
    muscle, names = test.stretched, model.names
    rec = test.recording
    passive = simulate(model, reflex_stimulus(muscle, amplitude=config.reflex_amplitude),
                       sample_rate=config.sample_rate, method=config.method)
    length = names.length(muscle)
    out = test.to_dict()
    out.update(
        antagonist=list(test.commands(names.motor(names.antagonist[muscle]))),
        stretch_cm=float(100 * (rec.channel(length).max() - rec.channel(length)[0])),
        passive_stretch_cm=float(100 * (passive.channel(length).max() - passive.channel(length)[0])),
        max_abs_command=_largest_command(test),
    )
    out["limit_reached"] = config.reflex_limit is not None and out["max_abs_command"] > config.reflex_limit
    return out


def _largest_command(test):
    """Largest eq. 10 command magnitude of any motor in any window (before the limit)."""
    return max((float(np.abs(w.command).max()) for w in test.windows), default=0.0)


def outcome(config, seed, *, thresholds=(), reflex=True):
    """Run one experiment and return its JSON-ready record.

    Parameters
    ----------
    config : ExperimentConfig
    seed : int
    thresholds : sequence of float
        Extra learner thresholds T: the same recording is refitted at each
        and checked (``record["thresholds"][str(T)]``).
    reflex : bool
        Run the reflex tests of ``config.reflex_muscles``.

    Returns
    -------
    dict
        ``seed``; the connectivity check (``correct``, ``score``, counts,
        ``expected``, ``learned``); ``thresholds``; ``bands`` (each sensor's
        noise-band half-width over its derivative scale); ``twitches``
        (:func:`twitch_response` per leg muscle); ``reflex`` (per stretched
        muscle, :meth:`ReflexTest.to_dict` plus the antagonist's commands,
        the stretch in cm with and without reflexes, the largest eq. 10
        command of any motor and whether it reached the controller's limit).
    """
    result = run_experiment(config, seed, reflex=reflex)
    learner, plan = result.learner, result.plan
    record = {"seed": int(seed), **result.check.to_dict()}
    record["thresholds"] = {}
    for t in thresholds:
        refit = config.learner(seed, threshold=t).fit(result.recording, rest_until=plan.rest_until)
        check = check_connectivity(refit.Q_, config.muscle, refit.motor_names_, refit.sensor_names_)
        record["thresholds"][str(float(t))] = check.to_dict()
    half = np.maximum(-learner.noise_min_, learner.noise_max_)
    record["bands"] = dict(zip(learner.sensor_names_, (half / learner.derivative_scale_).tolist()))
    model = config.model()
    record["twitches"] = {m: twitch_response(result.recording, plan.twitches, m, names=model.names)
                          for m in model.names.leg}
    record["reflex"] = {m: _reflex_record(test, model, config) for m, test in result.reflexes.items()}
    return record


def gain_scan(config, seed, *, gains, muscle="RQ", n_commands=8):
    """One learning stage, then the reflex test of ``muscle`` at every gain in ``gains``.

    Parameters
    ----------
    config : ExperimentConfig
        The experiment's configuration.
    seed : int
        Seed of the learning stage.
    gains : sequence of float
        The reflex gains to test (``reflex_gain``).
    muscle : str
        The stretched leg muscle.
    n_commands : int
        How many commands of each test to keep.

    Returns
    -------
    dict
        ``seed``, ``correct``, and ``gains``: per gain (as given) the first
        ``n_commands`` commands of the stretched muscle and of its
        antagonist, and the largest command magnitude of the whole test.
    """
    result = run_experiment(config, seed, reflex=False)
    model = config.model()
    out = {"seed": int(seed), "correct": result.check.correct, "gains": []}
    for g in gains:
        test = reflex_test(model, result.learner, replace(config, reflex_gain=float(g)), muscle)
        out["gains"].append({
            "gain": float(g),
            "commands": list(test.commands()[:n_commands]),
            "antagonist": list(test.commands(model.names.motor(model.names.antagonist[muscle]))[:n_commands]),
            "max_abs_command": _largest_command(test),
        })
    return out


def rule_comparison(config, seed, *, delays=(), noise=()):
    """One learning stage and every rule fitted to it (:func:`~reflexlite.comparison.compare_rules`).

    Each rule with its defaults (``config``'s rule, threshold and lag are
    not used); scored against ``config.muscle``'s expected table, as
    recorded and with the sensors ``delays`` samples late or with sensor
    noise of the ``noise`` levels.

    Parameters
    ----------
    config : ExperimentConfig
        The experiment's configuration.
    seed : int
        Seed of the learning stage.
    delays : sequence of int
        Sensor delays in samples to score the rules at as well.
    noise : sequence of float
        Sensor-noise levels (fractions of each sensor's range) to score them at as well.

    Returns
    -------
    dict
        ``seed`` and ``conditions``: ``{condition: {rule: scores}}``.
    """
    from .comparison import compare_rules

    plan = learning_schedule(config.protocol, seed)
    recording = simulate(config.model(), plan.schedule, sample_rate=config.sample_rate, method=config.method)
    return {"seed": int(seed),
            "conditions": compare_rules(recording, config.muscle, rest_until=plan.rest_until,
                                        seed=seed, delays=delays, noise=noise)}


def first_reflexes(config, seed, *, muscles=HIP.leg, matched=()):
    """One learning stage, every rule fitted to it, and each rule's first reflex command per stretched muscle.

    The first window is gain-free in sign (:func:`reflexlite.comparison.first_window`),
    so rules whose ``Q`` are on different scales compare there. For the
    muscles in ``matched`` the whole reflex test (:func:`~reflexlite.experiments.reflex_test`)
    is run as well, with each rule's gain set so that its first command
    equals the thesis rule's.

    Parameters
    ----------
    config : ExperimentConfig
        The experiment's configuration.
    seed : int
        Seed of the learning stage.
    muscles : sequence of str
        The leg muscles to stretch, one reflex test each.
    matched : sequence of str
        The muscles whose whole reflex test is run at the matched gain.

    Returns
    -------
    dict
        ``seed`` and ``rules``: per rule, per stretched muscle, the first
        command of the stretched muscle (``command``) and of its antagonist
        (``antagonist``), and the force and length sensors' shares of the
        former (``force_part``, ``length_part``); None where the stretch never
        leaves the noise bands. For a ``matched`` muscle also ``gain`` and
        ``test`` (:meth:`ReflexTest.to_dict` at that gain).
    """
    from .comparison import first_window, fit_rule
    from .learner import RULES

    plan = learning_schedule(config.protocol, seed)
    model = config.model()
    recording = simulate(model, plan.schedule, sample_rate=config.sample_rate, method=config.method)
    stretches = {m: simulate(model, reflex_stimulus(m, amplitude=config.reflex_amplitude),
                             sample_rate=config.sample_rate, method=config.method) for m in muscles}
    out = {}
    for rule in RULES:
        learner = fit_rule(recording, rule, rest_until=plan.rest_until, seed=seed)
        out[rule] = {}
        for m, stretch in stretches.items():
            w = first_window(learner, stretch, q_units=config.reflex_q_units)
            if w is None:
                out[rule][m] = None
                continue
            names = model.names
            i, k = w.motor_names.index(names.motor(m)), w.motor_names.index(names.motor(names.antagonist[m]))
            out[rule][m] = {"command": float(w.command[i]), "antagonist": float(w.command[k]),
                            "force_part": float(w.force_part[i]), "length_part": float(w.length_part[i])}
            if m in matched:
                gain = config.reflex_gain * out["thesis"][m]["command"] / out[rule][m]["command"]
                test = reflex_test(model, learner, replace(config, reflex_gain=gain), m)
                out[rule][m].update(gain=gain, test=test.to_dict())
    return {"seed": int(seed), "rules": out}


_FUNCTIONS = {"outcome": outcome, "gain_scan": gain_scan, "rule_comparison": rule_comparison,
              "first_reflexes": first_reflexes}


def _key(function, config, seed, kwargs):
    blob = json.dumps({"function": function, "config": repr(config), "seed": int(seed), "kwargs": kwargs,
                       "version": __version__, "code": code_fingerprint()}, sort_keys=True, default=repr)
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


def _call(function, config, seed, kwargs):
    return _FUNCTIONS[function](config, seed, **kwargs)


def run_study(configs, seeds, *, function="outcome", cache=None, workers=None, progress=None, **kwargs):
    """``function(config, seed, **kwargs)`` for every configuration and seed, cached and in parallel.

    The runs go through the sweep's engines (:func:`reflexlite.sweep.engines.run_all`)
    and the records into a :class:`reflexlite.sweep.store.JsonStore`, keyed
    by the configuration, the seed, ``kwargs`` and the code fingerprint.

    Parameters
    ----------
    configs : ExperimentConfig or sequence of ExperimentConfig
    seeds : int or sequence of int
        ``N`` means seeds 0 .. N-1.
    function : {"outcome", "gain_scan", "rule_comparison", "first_reflexes"}
    cache : path or None
        Directory of the records (one JSON file per run, written atomically);
        a run whose file exists is not recomputed (one that is not valid JSON
        is, with a warning).
    workers : int or None
        Local worker processes (``None``: one per available core; 1: serial).
    progress : callable or None
        ``progress(index, records)``, called once all seeds of
        ``configs[index]`` are done (cached ones at once), in order.
    **kwargs
        Passed on to ``function`` (and part of the cache key).

    Returns
    -------
    list
        One list of records per configuration, one record per seed, in order
        (a single list if ``configs`` is one configuration).

    Raises
    ------
    ValueError
        For an unknown ``function``, a configuration that is not an
        :class:`ExperimentConfig` or a bad seed; any error of a run.
    """
    if function not in _FUNCTIONS:
        raise ValueError(f"function must be one of {', '.join(_FUNCTIONS)}, got {function!r}")
    single = isinstance(configs, ExperimentConfig)
    configs = [configs] if single else list(configs)
    for c in configs:
        if not isinstance(c, ExperimentConfig):
            raise ValueError(f"configs must be ExperimentConfig records, got {type(c).__name__}")
    if isinstance(seeds, int):
        seeds = range(check.integer("seeds", seeds, minimum=1))
    seeds = [check.integer("seeds", s, minimum=0) for s in seeds]
    kwargs = {k: (list(v) if isinstance(v, tuple) else v) for k, v in kwargs.items()}
    store = None if cache is None else JsonStore(cache, sort_keys=False)  # records keep their key order
    keys, calls = [], {}  # every run's key, in order; each distinct run's arguments, once
    for c in configs:
        for s in seeds:
            keys.append(_key(function, c, s, kwargs))
            calls.setdefault(keys[-1], (function, c, s, kwargs))
    done, todo = {}, []
    for key, args in calls.items():
        record, problem = (None, None) if store is None else store.read(key)
        if problem:
            warnings.warn(f"study record {store.path(key)} is {problem}; computing it again", RuntimeWarning,
                          stacklevel=2)
        if record is not None:
            done[key] = record
        else:
            todo.append((key, args))

    reported = [0]  # configurations reported to progress so far

    def report():
        while progress is not None and reported[0] < len(configs):
            block = keys[reported[0] * len(seeds):(reported[0] + 1) * len(seeds)]
            if not all(key in done for key in block):
                return
            progress(reported[0], [done[key] for key in block])
            reported[0] += 1

    def keep(key, record, exc):
        if exc is not None:
            raise exc
        done[key] = json.loads(json.dumps(record))  # fresh and cached records alike: plain JSON types
        if store is not None:
            store.save(key, done[key])
        report()

    report()

    workers = available_cores() if workers is None else check.integer("workers", workers, minimum=1)
    run_all(_call, todo, keep, workers=max(1, min(workers, len(todo))))
    records = [done[key] for key in keys]
    grouped = [records[i * len(seeds):(i + 1) * len(seeds)] for i in range(len(configs))]
    return grouped[0] if single else grouped


# --------------------------------------------------------------------------- reading the records
# The criteria by which the book's pages and its summary judge the records, in one place.


def stretch_reflex(test):
    """Figure 9's claim on one reflex-test record (``record["reflex"][muscle]``).

    True when the stretch reflex fires while the stretch is on, the
    antagonist's first command is inhibitory, the stretched muscle's second
    command is below its first (the drop) and the stretch is shorter than
    without the controller.

    Parameters
    ----------
    test : dict
        A reflex-test record, as the study stores it.

    Returns
    -------
    bool
        Whether all four hold.
    """
    a = test["activations"]
    return bool(test["fires_during_stretch"] and len(a) > 1 and test["antagonist"][0] < 0 < a[0]
                and a[1] < a[0] and test["stretch_cm"] < test["passive_stretch_cm"])


def loop_growth(commands, windows=8):
    """Largest ``|command|`` of windows 2 to ``windows`` over the first's: above 1 the commands grow.

    Parameters
    ----------
    commands : sequence of float
        Successive commands of one motor.
    windows : int
        How many windows to look at, the first included.

    Returns
    -------
    float
        The ratio; nan when there is no first command or it is 0.
    """
    later = [abs(c) for c in commands[1:windows]]
    return max(later, default=0.0) / abs(commands[0]) if commands and commands[0] else float("nan")


def no_significant_effect(base, others, alpha=0.05):
    """True when no group of flags in ``others`` differs from ``base`` by Fisher's exact test at ``alpha``.

    Parameters
    ----------
    base : sequence of bool
        The reference group's flags (e.g. correct per seed).
    others : iterable of sequence of bool
        The groups compared with it.
    alpha : float
        The significance level.

    Returns
    -------
    bool
        True when every two-sided p-value is at least ``alpha``.
    """
    from scipy.stats import fisher_exact

    def row(flags):
        flags = [bool(f) for f in flags]
        return [sum(flags), len(flags) - sum(flags)]

    return all(fisher_exact([row(base), row(other)])[1] >= alpha for other in others)


def success_curve(records_by_p, threshold=None):
    """Strict and per-entry success per ``p`` from :func:`outcome` records.

    Parameters
    ----------
    records_by_p : dict
        ``p`` -> list of records.
    threshold : float or None
        A threshold the records were refitted at (``outcome(thresholds=...)``);
        ``None``: the configuration's own.

    Returns
    -------
    list of dict
        Per ``p`` (sorted): ``runs``, ``correct``, ``rate`` and its Wilson
        interval ``low``, ``high``; ``score`` and its Student-t interval
        ``score_low``, ``score_high``; mean ``false`` and ``missing``.
    """
    out = []
    for p in sorted(records_by_p):
        checks = [r if threshold is None else r["thresholds"][str(float(threshold))] for r in records_by_p[p]]
        k = sum(c["correct"] for c in checks)
        low, high = wilson_interval(k, len(checks))
        score, score_low, score_high = mean_interval([c["score"] for c in checks])
        out.append({"p": p, "runs": len(checks), "correct": k, "rate": k / len(checks), "low": low,
                    "high": high, "score": score, "score_low": score_low, "score_high": score_high,
                    "false": float(np.mean([c["false_connections"] for c in checks])),
                    "missing": float(np.mean([c["missing_connections"] for c in checks]))})
    return out


def cliff(rows, at=0.1, until=0.3):
    """The thesis's Experiment 2 claim on a :func:`success_curve`: right up to ``at``, wrong above.

    Parameters
    ----------
    rows : list of dict
        The rows of :func:`success_curve`.
    at : float
        The largest ``p`` at which the thesis says learning succeeds.
    until : float
        The largest ``p`` of the range above ``at`` checked for failure.

    Returns
    -------
    (bool, bool)
        Whether at every ``0 < p <= at`` most seeds are right with the
        Wilson interval above one half, and whether at every
        ``at < p <= until`` most are wrong with the interval below one half.
    """
    right = all(r["low"] > 0.5 for r in rows if 0 < r["p"] <= at)
    wrong = all(r["high"] < 0.5 for r in rows if at < r["p"] <= until)
    return right, wrong


def half_point(rows):
    """Smallest ``p`` of a :func:`success_curve` at which at most half of the seeds are right (nan: none).

    Parameters
    ----------
    rows : list of dict
        The rows of :func:`success_curve`.

    Returns
    -------
    float
        That ``p``, or nan when every ``p`` has a majority right.
    """
    return next((r["p"] for r in rows if r["rate"] <= 0.5), float("nan"))
