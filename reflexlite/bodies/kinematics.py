"""A chain's geometry: its coordinates and the frames of its segments.

:func:`frames` is the one implementation of the chain's geometry, shared by
:class:`~reflexlite.bodies.chain.Chain` (on arrays), its fast scalar forms
(:mod:`reflexlite.bodies.scalar`) and the muscle paths (:mod:`reflexlite.bodies.paths`).

Coordinates
-----------
The limb's frame has its first joint (the hip) at the origin, ``x`` forward
and ``y`` up, as in :mod:`reflexlite.bodies.hip`. Segment ``k`` (``k = 1..n``; the
thigh, then the shank) hangs from joint ``k`` at its proximal end; joint
``k + 1`` sits at its distal end, ``length_k`` further along its long axis.
The joint angle ``q_k`` is the rotation of segment ``k`` relative to segment
``k - 1`` (to the pelvis for ``k = 1``), counter-clockwise positive; all
zero is the chain hanging straight down. At the hip, positive is flexion
(the knee moves forward); at the knee, positive straightens the shank past
the thigh's line (extension), so knee *flexion* is negative. The absolute
angle of segment ``k`` is ``theta_k = q_1 + ... + q_k``, its long axis points
along ``d(theta) = (sin theta, -cos theta)`` and its forward axis along
``f(theta) = (cos theta, sin theta)``. A point fixed to segment ``k`` is given
in segment coordinates ``(u, v)``: ``u`` forward of the long axis, ``v`` down
along it from joint ``k``; its world position is ``p_k + u f + v d``.
"""

from __future__ import annotations

import math

__all__ = ["frames"]


def frames(q, lengths, cos=math.cos, sin=math.sin):
    """Kinematics of a chain: one ``(cos theta, sin theta, x, y)`` per frame.

    The one implementation of the chain's geometry. Frame 0 is the pelvis
    (``(1, 0, 0, 0)``); frame ``k`` is segment ``k``: the cosine and sine of
    its absolute angle and the world position of its proximal joint.

    Parameters
    ----------
    q : sequence of float or of ndarray
        Joint angles ``q_1 .. q_n`` (rad).
    lengths : sequence of float
        Segment lengths.
    cos, sin : callable
        ``math.cos``/``math.sin`` for floats (fast), ``np.cos``/``np.sin`` for arrays.

    Returns
    -------
    list of tuple
        ``n + 1`` frames.
    """
    out = [(1.0, 0.0, 0.0, 0.0)]
    theta, x, y = 0.0, 0.0, 0.0
    for qk, length in zip(q, lengths):
        theta = theta + qk
        c, s = cos(theta), sin(theta)
        out.append((c, s, x, y))
        x, y = x + length * s, y - length * c
    return out
