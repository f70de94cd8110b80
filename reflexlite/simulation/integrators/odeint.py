"""``method="odeint"``: ODEPACK's LSODA driven from Fortran.

Why it is faster than :func:`scipy.integrate.solve_ivp`. ``solve_ivp`` takes
every step in Python (a dozen small NumPy operations per stage, and a
dense-output object for every step that holds a sample), which costs more
than the right-hand side itself. :func:`scipy.integrate.odeint` runs LSODA's
step loop and its interpolation to the sample times in Fortran and calls back
into Python only for the right-hand side. LSODA uses Adams methods while the
Hill body is not stiff and switches to BDF where the ECCEROBOT drive train is.

Integrating each leg on its own (:func:`reflexlite.simulation.simulate.simulate`'s
``limbs="separate"``) costs more evaluations on the Hill body (each leg takes
about as many steps as the pair) but each costs half; on the stiff ECCEROBOT
body it saves evaluations as well (the finite-difference Jacobians are the
leg's, half the columns). ``benchmarks/results.md`` has the measurements;
the accuracy is :data:`reflexlite.simulation.simulate.DEFAULTS`'.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import odeint

_MXSTEP = 1_000_000  # steps allowed between two output times (the default 500 can fail on stiff waits)


def integrate(f, a, b, y, t_eval, rtol, atol):
    """Integrate ``dy/dt = f(t, y)`` on ``[a, b]`` from ``y`` with :func:`scipy.integrate.odeint`.

    Parameters
    ----------
    f : callable
        ``f(t, y) -> sequence`` of derivatives.
    a, b : float
        The interval.
    y : ndarray, shape (n,)
        State at ``a``.
    t_eval : ndarray
        Output times in ``(a, b]``, increasing, the last one ``b``.
    rtol, atol : float
        LSODA's tolerances.

    Returns
    -------
    states : ndarray, shape (n, len(t_eval))
    nfev : int
        Right-hand-side evaluations.
    """
    times = np.concatenate([[a], t_eval])
    sol, info = odeint(f, y, times, tfirst=True, rtol=rtol, atol=atol, full_output=True, mxstep=_MXSTEP)
    if info["message"] != "Integration successful.":
        raise RuntimeError(f"odeint (LSODA) failed on [{a}, {b}] s: {info['message']}")
    return sol[1:].T, int(info["nfe"][-1])


#: ODEPACK's wrapper copies ``f``'s result into its own array before it calls
#: ``f`` again, so ``f`` may return one buffer it overwrites
#: (:func:`reflexlite.model.ode.limb_rhs`'s ``reuse``).
integrate.copies_result = True
