"""Learning rules, one a module.

:data:`reflexlite.learning.learner.RULES` lists every rule by name.

- :mod:`~reflexlite.learning.thesis`: the thesis's rule, eqs. 6-9, one pure
  function per equation;
- :mod:`~reflexlite.learning.differential`: differential Hebbian learning,
  motor change times sensor change summed over lags;
- :mod:`~reflexlite.learning.hebbian`: an online Hebbian rule from small
  random weights, with a learning curve.

A rule is a small parameter holder (:class:`Rule`) whose ``learn(phase,
threshold, max_lag)`` takes the :class:`LearningPhase` that the learner
prepares and returns a :class:`RuleResult`.
"""

from .differential import DifferentialRule, differential_hebbian
from .hebbian import HebbianRule, hebbian_weights
from .rule import LearningPhase, Rule, RuleResult, thresholded
from .thesis import ThesisRule

__all__ = [
    "DifferentialRule",
    "HebbianRule",
    "LearningPhase",
    "Rule",
    "RuleResult",
    "ThesisRule",
    "differential_hebbian",
    "hebbian_weights",
    "thresholded",
]
