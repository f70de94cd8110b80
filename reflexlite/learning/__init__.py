"""Learning the connectivity: the learner, its learning rules and what they receive.

The learning stage is a rest (the thesis's noise collection) followed by the
twitch phase: single muscle twitches of every leg muscle in turn.

- :mod:`~reflexlite.learning.learner` -- :class:`~reflexlite.learning.learner.ConnectivityLearner`, the
  scikit-learn style estimator, and :data:`~reflexlite.learning.learner.RULES`, its rules by name;
- :mod:`~reflexlite.learning.twitch_phase` -- :class:`~reflexlite.learning.twitch_phase.TwitchPhase`, the
  signals after the rest as every rule receives them (derivatives, the rest's
  noise bands, eq. 9's scale), with the refusals of what cannot be learned;
- :mod:`~reflexlite.learning.rule` -- :class:`~reflexlite.learning.rule.Rule`, the base of a rule, and
  :class:`~reflexlite.learning.rule.RuleResult`;
- :mod:`~reflexlite.learning.thesis` -- the thesis's rule, eqs. 6-9, one pure
  function per equation;
- :mod:`~reflexlite.learning.differential` -- differential Hebbian learning,
  motor change times sensor change summed over lags;
- :mod:`~reflexlite.learning.hebbian` -- an online Hebbian rule from small
  random weights, with a learning curve.
"""

from .differential import DifferentialRule, differential_hebbian
from .hebbian import HebbianRule, hebbian_weights
from .learner import RULES, ConnectivityLearner, NotFittedError, seeded_rule
from .rule import Rule, RuleResult
from .thesis import (
    ThesisRule,
    adjacency,
    binarize_motors,
    binarize_sensors,
    connectivity,
    noise_bounds,
    quantify,
    sensor_derivative,
)
from .twitch_phase import SampleError, TwitchPhase, twitch_phase

__all__ = [
    "RULES",
    "ConnectivityLearner",
    "DifferentialRule",
    "HebbianRule",
    "NotFittedError",
    "Rule",
    "RuleResult",
    "SampleError",
    "ThesisRule",
    "TwitchPhase",
    "adjacency",
    "binarize_motors",
    "binarize_sensors",
    "connectivity",
    "differential_hebbian",
    "hebbian_weights",
    "noise_bounds",
    "quantify",
    "seeded_rule",
    "sensor_derivative",
    "twitch_phase",
]
