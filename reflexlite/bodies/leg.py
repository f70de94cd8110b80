"""The six-muscle leg: thigh and shank on a hip and a knee, mono- and biarticular muscles.

The 2D leg of the thesis's follow-ups (Marques et al. 2012-2014), on both
sides of a fixed pelvis. Muscle codes (channels ``M_RHF``, ``L_LHAM``, ...):

=====  ========================================  ===================  ==========
code   muscle                                    action               joints
=====  ========================================  ===================  ==========
HF     hip flexor (iliopsoas)                    hip flexion          hip
HE     hip extensor (gluteus maximus)            hip extension        hip
KE     knee extensor (vasti)                     knee extension       knee
KF     knee flexor (biceps femoris short head)   knee flexion         knee
RF     rectus femoris                            hip flexion,         hip, knee
                                                 knee extension
HAM    hamstrings                                hip extension,       hip, knee
                                                 knee flexion
=====  ========================================  ===================  ==========

External muscles (the environment: stimuli, perturbations, the reflex
test), world anchors pulling on a segment: ``E1`` in front of the thigh and
``E2`` behind it (the thesis hip's Ext1 and Ext2), ``E3`` in front of the
shank and ``E4`` behind it. Which muscles each one lengthens is
:data:`LEG_STRETCHES` (``tests/test_bodies_leg.py`` checks it against the
body's predicted response, :func:`reflexlite.expected.prediction.stretch_response`).

Defaults: human proportions scaled to the thesis's thigh (0.4 m, 1.2 kg).
Segment mass fractions, centres of mass and radii of gyration are Winter's
(*Biomechanics and Motor Control of Human Movement*, table 4.1): thigh 0.100
of body mass, centre of mass at 0.433 of its length from the hip, radius of
gyration about it 0.323 of its length; shank and foot together 0.061 of body
mass (0.732 kg here), centre of mass 0.606 of the shank's length from the
knee, radius of gyration 0.416 of it; the shank as long as the thigh.
Moment arms at the hanging posture, a few cm as in human legs: HF 5.3, HE
6.0, RF 5.0 at the hip and 4.8 at the knee (over a via point fixed to the
thigh in front of the knee, a patella), KE 4.8, KF 3.0, HAM 6.0 at the hip
and 3.4 at the knee. The knee has a weak passive spring (0.5 N m/rad,
relaxed at 20 degrees of flexion: passive tissues, scaled down from adult
values as the masses are) and both joints have smooth anatomical limits,
which a thesis twitch (activation 2 for 0.5 s) does not reach.

Damping. The knee keeps the thesis hip's 0.03 N m s/rad (the shank's inertia
about the knee, 0.063 kg m^2, is the thesis thigh's, 0.064). The hip carries
the whole leg (0.38 kg m^2): with 0.03 its slow mode would decay with a time
constant of 28 s and the leg would still swing when the next twitch comes
(20 s later), which the learner reads as connections between the legs.
0.23 N m s/rad gives the slow mode the thesis hip's time constant (4.4 s
against 4.3 s; the fast mode decays in 0.5 s).
"""

from __future__ import annotations

from .chain import Chain
from .limb import Limb
from .parts import PELVIS, Joint, Segment
from .paths import MusclePath
from .planar import PlanarBody

#: The six muscles of one leg, in channel order.
LEG_MUSCLES = ("HF", "HE", "KE", "KF", "RF", "HAM")
#: The external muscles of one leg.
EXTERNAL_MUSCLES = ("E1", "E2", "E3", "E4")

THIGH = Segment("thigh", length=0.4, mass=1.2, com=0.433 * 0.4, inertia=1.2 * (0.323 * 0.4) ** 2)
SHANK = Segment("shank", length=0.4, mass=0.732, com=0.606 * 0.4, inertia=0.732 * (0.416 * 0.4) ** 2)
HIP = Joint("hip", damping=0.23, limits=(-0.5, 2.0))
KNEE = Joint("knee", damping=0.03, stiffness=0.5, rest_angle=-0.35, limits=(-2.4, 0.17))


def _path(*points):
    return MusclePath(tuple(points))


#: Attachment points of the six muscles (pelvis: world (x, y); segments: (u, v)), m.
LEG_PATHS = {
    "HF": _path((PELVIS, (0.06, 0.15)), ("thigh", (0.045, 0.12))),
    "HE": _path((PELVIS, (-0.07, 0.10)), ("thigh", (-0.05, 0.15))),
    "KE": _path(("thigh", (0.035, 0.15)), ("thigh", (0.05, 0.38)), ("shank", (0.045, 0.07))),
    "KF": _path(("thigh", (-0.03, 0.22)), ("shank", (-0.03, 0.06))),
    "RF": _path((PELVIS, (0.05, 0.05)), ("thigh", (0.05, 0.38)), ("shank", (0.045, 0.07))),
    "HAM": _path((PELVIS, (-0.06, -0.02)), ("shank", (-0.03, 0.07))),
}

#: World anchors and insertions of the external muscles.
EXTERNAL_PATHS = {
    "E1": _path((PELVIS, (0.45, -0.30)), ("thigh", (0.0, 0.30))),
    "E2": _path((PELVIS, (-0.45, -0.30)), ("thigh", (0.0, 0.30))),
    "E3": _path((PELVIS, (0.45, -0.75)), ("shank", (0.0, 0.30))),
    "E4": _path((PELVIS, (-0.45, -0.75)), ("shank", (0.0, 0.30))),
}

#: Which leg muscles each external muscle lengthens when it pulls: those lengthened by
#: more than a tenth of the largest change over a 0.5 s pulse from rest
#: (:func:`reflexlite.expected.prediction.stretch_response`). A pull on the thigh also bends
#: the knee (the shank lags behind), and a pull on the shank also turns the hip, so
#: each muscle is stretched by two externals.
LEG_STRETCHES = {
    "E1": ("HE", "KE", "HAM"),
    "E2": ("HF", "KF", "RF"),
    "E3": ("HE", "KF", "HAM"),
    "E4": ("HF", "KE", "RF"),
}


#: Each muscle's antagonist: the one-joint pairs at each joint, the two two-joint muscles.
LEG_ANTAGONISTS = {"HF": "HE", "HE": "HF", "KE": "KF", "KF": "KE", "RF": "HAM", "HAM": "RF"}
#: Readable names.
LEG_LABELS = {"HF": "Hip flexor", "HE": "Hip extensor", "KE": "Knee extensor", "KF": "Knee flexor",
              "RF": "Rectus femoris", "HAM": "Hamstrings", "E1": "Ext1 (thigh, front)",
              "E2": "Ext2 (thigh, back)", "E3": "Ext3 (shank, front)", "E4": "Ext4 (shank, back)"}


def leg_limb(thigh=THIGH, shank=SHANK, hip=HIP, knee=KNEE, paths=None, externals=None, stretches=None):
    """One six-muscle leg as a :class:`~reflexlite.bodies.limb.Limb`.

    Antagonists and labels are :data:`LEG_ANTAGONISTS` and :data:`LEG_LABELS`
    for the muscles that keep their default codes.

    Parameters
    ----------
    thigh, shank : Segment
        The leg's segments, proximal first; default :data:`THIGH`, :data:`SHANK`.
    hip, knee : Joint
        The joints at the proximal end of the thigh and of the shank; default
        :data:`HIP`, :data:`KNEE`.
    paths : mapping of str -> MusclePath, optional
        The leg's muscles; default :data:`LEG_PATHS`.
    externals : mapping of str -> MusclePath, optional
        Default :data:`EXTERNAL_PATHS`.
    stretches : mapping of str -> tuple of str, optional
        Default :data:`LEG_STRETCHES`.

    Returns
    -------
    Limb
        The two-segment leg with its muscles and external stretchers.
    """
    muscles = dict(LEG_PATHS if paths is None else paths)
    exts = dict(EXTERNAL_PATHS if externals is None else externals)
    names = set(muscles) | set(exts)
    return Limb(
        Chain((thigh, shank), (hip, knee)),
        muscles=muscles,
        externals=exts,
        stretches=LEG_STRETCHES if stretches is None else stretches,
        antagonists={m: a for m, a in LEG_ANTAGONISTS.items() if m in muscles and a in muscles},
        labels={m: v for m, v in LEG_LABELS.items() if m in names},
    )


def leg_body(gravity=9.81, **limb):
    """Two six-muscle legs on a fixed pelvis, ``R`` and ``L`` alike.

    Parameters
    ----------
    gravity : float, default 9.81
        Gravitational acceleration in m/s^2.
    **limb
        Keyword arguments of :func:`leg_limb`, for both legs.

    Returns
    -------
    PlanarBody
        Named ``"leg"``: limbs ``R`` and ``L``, the same :func:`leg_limb`.
    """
    leg = leg_limb(**limb)
    return PlanarBody((("R", leg), ("L", leg)), gravity=gravity, name="leg")
