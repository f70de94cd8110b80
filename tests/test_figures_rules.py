"""Figures of the book page "Learning rules compared"."""

import numpy as np
import pytest
from matplotlib.figure import Figure

from reflexlite import figures
from reflexlite.expected.scores import LearningCurve

SUMMARY = {"thesis": {"score": 0.75, "selectivity": 0.88}, "differential": {"score": 0.875, "selectivity": 1.0},
           "hebbian": {"score": 1.0, "selectivity": 1.0}}


def test_rule_comparison_draws_one_row_per_condition_and_blanks():
    fig = figures.fig_rule_comparison([("physiological, p = 0", SUMMARY), ("MuJoCo, p = 0.1", {})])
    assert isinstance(fig, Figure)
    score, selectivity = fig.axes[:2]
    assert [t.get_text() for t in score.get_yticklabels()] == ["physiological, p = 0", "MuJoCo, p = 0.1"]
    texts = [t.get_text() for t in score.texts]
    assert texts[:3] == ["0.75", "0.88", "1.00"] and texts[3:] == ["–"] * 3
    assert [t.get_text() for t in selectivity.texts][:3] == ["0.88", "1.00", "1.00"]
    with pytest.raises(ValueError, match="empty"):
        figures.fig_rule_comparison([])


def test_learning_curves_one_panel_per_body():
    t = np.arange(5.0)
    curve = LearningCurve(t, np.linspace(0.5, 1, 5), np.linspace(0, 1, 5))
    fig = figures.fig_learning_curves({"Hill": curve, "physiological": curve})
    assert len(fig.axes) == 2 and fig.axes[1].get_title() == "physiological"
    np.testing.assert_array_equal(fig.axes[0].lines[0].get_ydata(), curve.selectivity)
    with pytest.raises(ValueError, match="empty"):
        figures.fig_learning_curves({})
