"""``method="odeint"``: ODEPACK's LSODA driven from Fortran (opt-in fast path).

Why it is faster than the reference. :func:`scipy.integrate.solve_ivp` takes
every step in Python (a dozen small NumPy operations per stage, and a
dense-output object for every step that holds a sample), which costs more
than the generated right-hand side itself. :func:`scipy.integrate.odeint`
runs LSODA's step loop and its interpolation to the sample times in Fortran
and calls back into Python only for the right-hand side. LSODA uses Adams
methods while the Hill body is not stiff and switches to BDF where the
ECCEROBOT drive train is.

Integrating each leg on its own (they share no state) was tried and
rejected: each leg then takes about as many steps as the pair, so the
right-hand-side evaluations double and the halved cost per evaluation does
not pay for them.

Accuracy. LSODA's error control differs from DOP853's, so the recording is
not the reference's to round-off. With the reference's tolerances (rtol
1e-6, atol 1e-9), over Experiment 1's learning stage (635 s before the 20 s settle phase was added), against an
rtol 1e-10 solution: lengths within 3e-7 m (the default DOP853 path: 2e-8 m)
and forces within 2e-5 N (Hill) or 2e-4 N (ECCEROBOT); the learned
connectivity signs are the same. ``tests/test_fast_paths.py`` checks looser
bounds on a shorter run: lengths within 1e-6 m and forces within 1e-3 N of
the reference path, identical motor columns and the same learned signs.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import odeint

from ..model import _compile_rhs

#: Method names of this module accepted by :func:`reflexlite.simulate`.
FAST_METHODS = ("odeint",)

_MXSTEP = 1_000_000  # steps allowed between two output times (the default 500 can fail on stiff waits)


def integrate_segment(model, levels, a, b, y, t_eval, rtol, atol):
    """Integrate ``model`` on ``[a, b]`` under constant ``levels`` from state ``y`` at ``a``.

    Parameters
    ----------
    model : HipModel
    levels : array_like, shape (8,)
        Activations in effect.
    a, b : float
        The interval.
    y : ndarray, shape (n_states,)
        State at ``a``.
    t_eval : ndarray
        Output times in ``(a, b]``, increasing, the last one ``b``.
    rtol, atol : float
        LSODA's tolerances.

    Returns
    -------
    states : ndarray, shape (n_states, len(t_eval))
    nfev : int
        Right-hand-side evaluations.
    """
    f = _compile_rhs(model, model._activations(levels))
    times = np.concatenate([[a], t_eval])
    sol, info = odeint(f, y, times, tfirst=True, rtol=rtol, atol=atol, full_output=True, mxstep=_MXSTEP)
    if info["message"] != "Integration successful.":
        raise RuntimeError(f"odeint (LSODA) failed on [{a}, {b}] s: {info['message']}")
    return sol[1:].T, int(info["nfe"][-1])
