"""The six-muscle leg drawn from its parameters and animated (the chain layout, the CLI on a leg recording)."""

import numpy as np
import pytest
from PIL import Image

from reflexlite.bodies import leg_body
from reflexlite.bodies.paths import path_length
from reflexlite.cli import main
from reflexlite.figures.animation import animate
from reflexlite.figures.pose import BodyLayout, layout_from_metadata
from reflexlite.model import BodyModel
from reflexlite.muscles import HillParams
from reflexlite.simulation.schedule import Schedule
from reflexlite.simulation.simulate import simulate


@pytest.fixture(scope="module")
def leg_twitch():
    model = BodyModel(leg_body(), HillParams())
    schedule = Schedule.from_segments([(0.5, {}), (0.5, {"RRF": 2.0, "LHAM": 2.0}), (1.5, {})],
                                      model.names.actuators)
    return simulate(model, schedule, extra=("kinematics",))


def test_the_recorded_leg_brings_its_own_layout(leg_twitch):
    layout = layout_from_metadata(leg_twitch.metadata)
    assert isinstance(layout, BodyLayout) and layout.limbs == ("R", "L")
    assert layout.angle_channels("R") == ("q_Rhip", "q_Rknee")
    assert all(c in leg_twitch.sensor_names for c in layout.angle_channels("L"))
    assert layout.muscles("R")[:6] == ("RHF", "RHE", "RKE", "RKF", "RRF", "RHAM")
    from reflexlite import BodyModel

    hip = simulate(BodyModel(), Schedule.constant(0.5))
    assert isinstance(layout_from_metadata(hip.metadata), BodyLayout)
    assert layout_from_metadata({}) is None
    with pytest.raises(ValueError, match="limb"):
        layout.pose("X", [0.0, 0.0])
    with pytest.raises(ValueError, match="2 joint angles"):
        layout.pose("R", [0.0])


def test_drawn_leg_matches_the_geometry(leg_twitch):
    layout = layout_from_metadata(leg_twitch.metadata)
    limb = leg_body().limb("R")
    k = 30
    q = [float(leg_twitch.channel(c)[k]) for c in layout.angle_channels("R")]
    pose = layout.pose("R", q)
    thigh, shank = limb.chain.lengths
    # hip at the origin, knee one thigh below it along the thigh, foot one shank further
    np.testing.assert_allclose(pose.chain[0], [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(pose.chain[1] - pose.chain[0]), thigh, rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(pose.chain[2] - pose.chain[1]), shank, rtol=1e-12)
    np.testing.assert_allclose(pose.chain[1], [thigh * np.sin(q[0]), -thigh * np.cos(q[0])], atol=1e-12)
    # every muscle's drawn polyline is as long as the recorded muscle
    for m in ("RHF", "RKE", "RRF", "RHAM"):
        drawn = np.sum(np.linalg.norm(np.diff(pose.muscles[m], axis=0), axis=1))
        assert drawn == pytest.approx(float(leg_twitch.channel(f"L_{m}")[k]), rel=1e-9)
        assert drawn == pytest.approx(path_length(limb.path(m[1:]), limb.chain, q), rel=1e-12)
    assert len(pose.muscles["RRF"]) == 3  # over its via point (the patella)


def test_the_leg_animates_and_its_muscles_follow_the_twitch(leg_twitch):
    anim = animate(leg_twitch, fps=4, dpi=30)
    assert anim.n_frames == 11
    k = 3  # t = 0.75 s: RRF twitching
    anim.draw(k)
    arts = anim.limb_artists[0]["R"]["muscles"]
    assert arts["RRF"].get_linewidth() > arts["RHE"].get_linewidth()
    assert anim.pose(k, limb="R").chain.shape == (3, 2)


def test_cli_animates_a_leg_recording(leg_twitch, tmp_path, capsys):
    path = tmp_path / "leg.npz"
    leg_twitch.save(path)
    out = tmp_path / "leg.gif"
    assert main(["animate", str(path), "--out", str(out), "--fps", "4", "--dpi", "30"]) == 0
    assert "wrote" in capsys.readouterr().out
    with Image.open(out) as gif:
        assert gif.n_frames == 11
