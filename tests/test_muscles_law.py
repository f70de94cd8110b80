"""The model's extension point: a muscle law with its own ODE state plugs in untouched."""

from dataclasses import dataclass

import numpy as np

from reflexlite import muscles
from reflexlite.model import BodyModel
from reflexlite.simulation.schedule import Schedule
from reflexlite.simulation.simulate import simulate

TAU = 0.05  # s


class FirstOrderMuscle(muscles.MuscleLaw):
    """A toy law: activation ``act`` follows the command with time constant TAU; F = g act + k (l - l0)."""

    state_names = ("act",)

    def __init__(self, params, rest_length):
        self.params, self.rest_length = params, rest_length

    def kernel(self, activation, offset):
        g, k, l0 = self.params.gain, self.params.k, self.rest_length

        def kernel(length, speed, y, dy):
            act = y[offset]
            dy[offset] = (activation - act) / TAU
            return g * act + k * (length - l0)

        return kernel

    def force(self, activation, length, speed, y, offset):
        return self.params.gain * y[offset] + self.params.k * (length - self.rest_length)

    def elastic_energy(self, length):
        return 0.5 * self.params.k * (length - self.rest_length) ** 2


@dataclass(frozen=True)
class FirstOrderParams:
    gain: float = 3.0
    k: float = 1.0
    name = "first_order"

    def bind(self, hanging_length):
        return FirstOrderMuscle(self, 0.8 * hanging_length)


def test_a_muscle_with_its_own_state_plugs_in(monkeypatch):
    monkeypatch.setitem(muscles.MUSCLE_MODELS, "first_order", FirstOrderParams)
    model = BodyModel(muscle=FirstOrderParams())
    assert model.state_names == ("q_R", "dq_R", "q_L", "dq_L", "act_RQ", "act_RB", "act_LQ", "act_LB")
    rec = simulate(model, Schedule.from_segments([(0.5, {}), (0.5, {"RQ": 2.0}), (1.0, {})]),
                   extra=("kinematics", "actuator"))
    t, act = rec.time, rec.channel("act_RQ")
    during = (t > 0.5) & (t <= 1.0)
    expected = 2.0 * (1.0 - np.exp(-(t[during] - 0.5) / TAU))  # first-order step response
    np.testing.assert_allclose(act[during], expected, rtol=1e-5, atol=1e-8)
    after = t > 1.0
    decay = expected[-1] * np.exp(-(t[after] - 1.0) / TAU)
    np.testing.assert_allclose(act[after], decay, rtol=1e-4, atol=1e-8)
    assert np.all(rec.channel("act_LB") == 0.0)
    # the force sensor reads the state, and the leg responds to it
    assert rec.channel("F_RQ")[during].max() > 5.0
    assert rec.channel("q_R").max() > rec.channel("q_R")[0] + 0.01
    # a law the defaults do not know: LSODA at the ECCEROBOT rtol, one atol for every state,
    # even for a state named like ECCEROBOT's spool speed (which has its own)
    assert rec.metadata["solver"] == {"method": "odeint", "rtol": 1e-6, "atol": 1e-9, "limbs": "separate",
                                      "nfev": rec.metadata["solver"]["nfev"]}
    monkeypatch.setattr(FirstOrderMuscle, "state_names", ("w",))
    named_w = BodyModel(muscle=FirstOrderParams())
    assert named_w.state_names[-1] == "w_LB"
    assert simulate(named_w, Schedule.constant(0.2)).metadata["solver"]["atol"] == 1e-9
