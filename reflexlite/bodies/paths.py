"""Muscle paths on a chain: straight lines through via points, and their geometry.

A :class:`MusclePath` is a sequence of points, each fixed to a frame of the
chain: the pelvis (world coordinates ``(x, y)`` relative to the limb's first
joint, ``y`` up) or a segment (segment coordinates ``(u, v)``, ``u`` forward
of its long axis, ``v`` down along it from its proximal joint; see
:mod:`reflexlite.bodies.chain`). The muscle runs in straight lines from each
point to the next (an origin, any via points, an insertion), so its length is
the sum of the pieces, and its tension ``F >= 0`` pulls every pair of
neighbouring points together.

Moment arms. Rotating joint ``j`` by ``dq_j`` turns every point distal of it
rigidly about the joint's position ``p_j``: a point ``P`` moves by
``dq_j R90 (P - p_j)``. A piece whose two ends are both distal of ``j`` (or
both proximal) keeps its length; a piece from ``a`` (proximal of ``j``) to
``b`` (distal) changes by ``(P_b - p_j) x e`` per radian, ``e`` its unit
vector from ``a`` to ``b`` and ``x`` the planar cross product. So

    dl/dq_j = sum over pieces spanning joint j of (P_b - p_j) x e,

and the moment-arm vector is ``r = -dl/dq``: a tension ``F`` applies the
joint torques ``F r`` (virtual work, ``tau . dq = -F dl``), and the muscle
lengthens at ``dl/dt = -r . dq``. A piece that spans the hip and the knee
(a biarticular muscle's) contributes to both entries.

:func:`path_law` is the one implementation: the right-hand side calls the law
it returns on floats, :func:`path_length`, :func:`moment_arms` and
:func:`lengthening_speed` call it on arrays.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from .. import _validate as check
from .chain import Chain

_MIN_PIECE = 1e-6  # m: neighbouring points closer than this at the hanging posture are rejected

# Every bad input raises ValueError, even a wrong type (the package's convention).
# ruff: noqa: TRY004


@dataclass(frozen=True)
class MusclePath:  # dataclass fields: numpydoc ignore=PR02
    """The attachment points of one muscle, origin first (an immutable, validated record).

    Parameters
    ----------
    points : sequence of (str, (float, float))
        ``(frame, point)`` pairs: ``frame`` is ``"pelvis"`` or a segment
        name; the point is world ``(x, y)`` on the pelvis, ``(u, v)`` on a
        segment, in m. At least two.

    Examples
    --------
    A rectus femoris from the pelvis over a via point at the front of the
    knee (fixed to the thigh) to the shank:

    >>> rf = MusclePath((("pelvis", (0.05, 0.03)), ("thigh", (0.05, 0.38)), ("shank", (0.04, 0.06))))
    >>> len(rf.points)
    3
    """

    points: tuple

    def __post_init__(self):
        try:
            pts = tuple(self.points)
        except TypeError:
            raise ValueError(f"points must be a sequence of (frame, (x, y)) pairs, "
                             f"got {self.points!r}") from None
        if len(pts) < 2:
            raise ValueError(f"points must hold at least two (frame, point) pairs, got {len(pts)}")
        out = []
        for k, item in enumerate(pts):
            try:
                frame, point = item
            except (TypeError, ValueError):
                raise ValueError(f"points[{k}] must be a (frame, (x, y)) pair, got {item!r}") from None
            if not isinstance(frame, str):
                raise ValueError(f"points[{k}] frame must be a frame name, got {frame!r}")
            out.append((frame, check.point(f"points[{k}]", point)))
        object.__setattr__(self, "points", tuple(out))

    @property
    def frames(self):  # property: numpydoc ignore=RT01
        """The frame names of the points, in order."""
        return tuple(f for f, _ in self.points)


def _compile(path, chain):
    """Pieces that move, as ``(fa, ua, va, fb, ub, vb, joints)``, and the constant length of the rest."""
    if not isinstance(path, MusclePath):
        raise ValueError(f"path must be a MusclePath, got {type(path).__name__}")
    if not isinstance(chain, Chain):
        raise ValueError(f"chain must be a Chain, got {type(chain).__name__}")
    pts = []
    for frame, (a, b) in path.points:
        k = chain.frame_index(frame)
        pts.append((k, a, -b) if k == 0 else (k, a, b))  # pelvis (x, y) -> (u, v) = (x, -y)
    pieces, constant = [], 0.0
    for (fa, ua, va), (fb, ub, vb) in itertools.pairwise(pts):
        if fa == fb:  # both ends on one body: a fixed length
            constant += float(np.hypot(ub - ua, vb - va))
            continue
        if fa > fb:  # orient every piece proximal -> distal
            (fa, ua, va), (fb, ub, vb) = (fb, ub, vb), (fa, ua, va)
        pieces.append((fa, ua, va, fb, ub, vb, tuple(range(fa + 1, fb + 1))))
    if not pieces:
        raise ValueError(f"path {path.frames} spans no joint: every point is on {path.frames[0]!r}")
    return tuple(pieces), constant


def path_law(path, chain):
    """The geometry of one muscle path as a function of the chain's kinematics.

    Parameters
    ----------
    path : MusclePath
    chain : Chain

    Returns
    -------
    callable
        ``law(F) -> (length, dl_dq)``: from the frames ``F`` of
        :func:`reflexlite.bodies.kinematics.frames` (floats or arrays), the path
        length in m and the tuple of ``dl/dq_j`` in m/rad, one per joint (0.0
        for a joint the path does not span).

    Notes
    -----
    A path of one moving piece on a chain of one or two segments (every
    muscle of the hip and of the six-muscle leg but the rectus femoris) gets
    a law written out for its case, about twice as fast as the general loop;
    both are the same arithmetic (``tests/test_bodies_chain.py`` compares
    them with each other and with finite differences).
    """
    pieces, constant = _compile(path, chain)
    n = chain.n_joints
    if len(pieces) == 1 and n <= 2:
        return _one_piece(pieces[0], constant, n)
    return _pieces(pieces, constant, n)


def _pieces(pieces, constant, n):
    def law(F):
        length = constant
        grad = [0.0] * n
        for fa, ua, va, fb, ub, vb, joints in pieces:
            ca, sa, xa, ya = F[fa]
            cb, sb, xb, yb = F[fb]
            bx = xb + ub * cb + vb * sb
            by = yb + ub * sb - vb * cb
            dx = bx - (xa + ua * ca + va * sa)
            dy = by - (ya + ua * sa - va * ca)
            d = (dx * dx + dy * dy) ** 0.5
            length = length + d
            for j in joints:  # (P_b - p_j) x e, e = (dx, dy) / d
                xj, yj = F[j][2], F[j][3]
                grad[j - 1] = grad[j - 1] + ((bx - xj) * dy - (by - yj) * dx) / d
        return length, tuple(grad)

    return law


def _one_piece(piece, constant, n):
    # the loop of _pieces unrolled for one piece on a chain of one or two segments
    fa, ua, va, fb, ub, vb, _ = piece
    if fa == 0 and fb == 1:  # pelvis to the first segment: the thesis hip's path law
        hip = hinge_law((ua, -va), (ub, vb))

        if n == 1:

            def law(F):
                length, g = hip(F[1][0], F[1][1])
                return constant + length, (g,)

        else:

            def law(F):
                length, g = hip(F[1][0], F[1][1])
                return constant + length, (g, 0.0)

    elif fa == 0:  # pelvis to segment 2: spans both joints
        ax, ay = ua, -va

        def law(F):
            c, s, kx, ky = F[2]
            bx = kx + ub * c + vb * s
            by = ky + ub * s - vb * c
            dx, dy = bx - ax, by - ay
            d = (dx * dx + dy * dy) ** 0.5
            return constant + d, ((bx * dy - by * dx) / d, ((bx - kx) * dy - (by - ky) * dx) / d)

    else:  # segment 1 to segment 2: spans the second joint only

        def law(F):
            ca, sa = F[1][0], F[1][1]
            c, s, kx, ky = F[2]
            bx = kx + ub * c + vb * s
            by = ky + ub * s - vb * c
            dx = bx - (ua * ca + va * sa)
            dy = by - (ua * sa - va * ca)
            d = (dx * dx + dy * dy) ** 0.5
            return constant + d, (0.0, ((bx - kx) * dy - (by - ky) * dx) / d)

    return law


def hinge_law(origin, insertion):
    """The geometry of a straight path across one hinge, as a function of the joint angle.

    A path from a point fixed to the pelvis to a point on a one-joint
    chain's segment (every muscle of the thesis's hip): the one law of such a
    path, which :func:`angle_law` returns and the right-hand side calls for
    every such muscle at every evaluation.

    Parameters
    ----------
    origin : (float, float)
        Pelvis point ``(ox, oy)`` (world coordinates relative to the hinge).
    insertion : (float, float)
        Segment point ``(u, v)`` (segment coordinates).

    Returns
    -------
    callable
        ``path(cos_q, sin_q) -> (length, dlength_dq)`` in m and m/rad, for
        floats or arrays.
    """
    (ox, oy), (u, v) = origin, insertion
    # The squared length |u f + v d - o|^2 (f = (cos q, sin q), d = (sin q, -cos q)) is
    # a + b cos q + e sin q: half the operations of forming the vector, on the hot path
    # (the cancellation in a costs under one digit for the hip's paths, a/length^2 < 10)
    a, b, e = u * u + v * v + ox * ox + oy * oy, 2.0 * (oy * v - ox * u), -2.0 * (ox * v + oy * u)

    def path(cos_q, sin_q):
        length = (a + b * cos_q + e * sin_q) ** 0.5
        return length, (e * cos_q - b * sin_q) / (length + length)

    return path


def angle_law(path, chain):
    """The hip's path law in ``(cos q, sin q)`` for a path on a one-joint chain, or None.

    A path of one straight piece from the pelvis to the chain's one segment
    (every muscle of the thesis's hip) is :func:`hinge_law`:
    ``law(cos_q, sin_q) -> (length, dl_dq)``, one call where :func:`path_law`
    makes two. None for any other path (via points, another chain).

    Parameters
    ----------
    path : MusclePath
        The muscle's attachment points.
    chain : Chain
        The chain the path's frames belong to.

    Returns
    -------
    callable or None
        ``law(cos_q, sin_q) -> (length, dl_dq)``, or None if the path is not
        one straight piece from the pelvis to a one-joint chain's segment.

    Raises
    ------
    ValueError
        If ``path`` is not a MusclePath, ``chain`` not a Chain, a frame of the
        path is not one of the chain's, or the path spans no joint.
    """
    pieces, constant = _compile(path, chain)
    if chain.n_joints != 1 or len(pieces) != 1 or constant != 0.0:
        return None
    _, ua, va, _, ub, vb, _ = pieces[0]
    return hinge_law((ua, -va), (ub, vb))


def spanned_joints(path, chain):
    """Indices (0-based) of the joints a path spans, in order.

    Parameters
    ----------
    path : MusclePath
        The muscle's attachment points.
    chain : Chain
        The chain the path's frames belong to.

    Returns
    -------
    tuple of int
        The spanned joints' indices, ascending.

    Raises
    ------
    ValueError
        If ``path`` is not a MusclePath, ``chain`` not a Chain, a frame of the
        path is not one of the chain's, or the path spans no joint.
    """
    pieces, _ = _compile(path, chain)
    return tuple(sorted({j - 1 for piece in pieces for j in piece[6]}))


def _evaluate(path, chain, q):
    q = np.asarray(q, dtype=float)
    length, grad = path_law(path, chain)(chain.frames(q))
    shape = q.shape[1:]
    return np.broadcast_to(length, shape) * 1.0, np.array([np.broadcast_to(g, shape) for g in grad])


def path_length(path, chain, q):
    """Length of the path at joint angles ``q``.

    Parameters
    ----------
    path : MusclePath
        The muscle's attachment points.
    chain : Chain
        The chain the path's frames belong to.
    q : array_like, shape (n,) or (n, T)
        Joint angles (rad).

    Returns
    -------
    ndarray, shape () or (T,)
        The path length in m.

    Raises
    ------
    ValueError
        As :func:`path_law`.
    """
    return _evaluate(path, chain, q)[0]


def moment_arms(path, chain, q):
    """Moment-arm vector ``r = -dl/dq``: positive raises the joint angle.

    Parameters
    ----------
    path : MusclePath
        The muscle's attachment points.
    chain : Chain
        The chain the path's frames belong to.
    q : array_like, shape (n,) or (n, T)
        Joint angles (rad).

    Returns
    -------
    ndarray, shape (n,) or (n, T)
        One moment arm in m per joint.

    Raises
    ------
    ValueError
        As :func:`path_law`.
    """
    return -_evaluate(path, chain, q)[1]


def lengthening_speed(path, chain, q, dq):
    """Lengthening speed ``dl/dt = -r . dq`` (positive when lengthening).

    Parameters
    ----------
    path : MusclePath
        The muscle's attachment points.
    chain : Chain
        The chain the path's frames belong to.
    q, dq : array_like, shape (n,) or (n, T)
        Joint angles (rad) and speeds (rad/s), of one shape.

    Returns
    -------
    ndarray, shape () or (T,)
        The lengthening speed in m/s.

    Raises
    ------
    ValueError
        As :func:`path_law`.
    """
    grad = _evaluate(path, chain, q)[1]
    return np.sum(grad * np.asarray(dq, dtype=float), axis=0)


def point_positions(path, chain, q):
    """World positions of the path's points (for drawing).

    Parameters
    ----------
    path : MusclePath
        The muscle's attachment points.
    chain : Chain
        The chain the path's frames belong to.
    q : array_like, shape (n,) or (n, T)
        Joint angles (rad).

    Returns
    -------
    ndarray, shape (n_points, 2) or (n_points, 2, T)
        ``(x, y)`` in m of each point, origin first.
    """
    return np.array([chain.point_position(frame, point, q) for frame, point in path.points])
