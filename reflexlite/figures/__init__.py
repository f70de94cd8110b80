"""Figures of the thesis, one function per figure.

Each takes the data it draws and a matplotlib ``ax`` or ``fig`` (created
headless when omitted) and returns the figure.
"""

from .experiment1 import fig5_motor_activity, fig8_connectivity, fig9_reflex_response

__all__ = ["fig5_motor_activity", "fig8_connectivity", "fig9_reflex_response"]
