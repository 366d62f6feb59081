"""Property-based fuzzing: no robot state ever ends inside an obstacle."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from microbot_rl import CurvedVessel, RobotParams, Simulator, StraightVessel, place_rbcs
from microbot_rl.world.rbc import rbcs_contain


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    radius=st.floats(4.0, 30.0),
    fraction=st.sampled_from([0.0, 0.03, 0.08]),
    curved=st.booleans(),
    seed=st.integers(0, 10_000),
    noise=st.booleans(),
    flow=st.tuples(*[st.floats(-80.0, 80.0)] * 3),
)
def test_no_state_ever_inside_an_obstacle(radius, fraction, curved, seed, noise, flow):
    vessel = (
        CurvedVessel(amplitude=radius / 3, mean_radius=radius + 12, length=80.0) if curved else StraightVessel(radius, 60.0)
    )
    rng = np.random.default_rng(seed)
    try:
        scene = place_rbcs(vessel, fraction, seed=seed, max_attempts_per_rbc=300)
    except Exception:
        scene = place_rbcs(vessel, 0.0, seed=seed)
    starts = vessel.sample_inside(rng, 256, 1.0)
    starts = starts[~scene.blocked(starts)][:16]
    sim = Simulator(scene, RobotParams(noise=noise, flow=flow), n_robots=len(starts), seed=seed)
    sim.reset(starts, rng.normal(size=(len(starts), 3)))
    any_collision = False
    for _ in range(40):
        any_collision |= sim.step(rng.uniform(-1.0, 1.0, (len(starts), 2))).any()
        inside_rbc = rbcs_contain(scene.centres, scene.axes, scene.scales, sim.pos, pad=1.0)
        outside = vessel.outside(sim.pos, wall_pad=1.0, end_pad=0.0)
        assert not (inside_rbc | outside).any()
    if np.linalg.norm(flow) > 60:  # a strong flow always pushes someone into a wall
        assert any_collision


def test_a_robot_driven_at_a_wall_stops_there_and_reports_it():
    scene = place_rbcs(StraightVessel(10.0, 100.0), 0.0, seed=0)
    sim = Simulator(scene, RobotParams(noise=False), n_robots=1)
    sim.reset([[0.0, 0.0, 50.0]], [[1.0, 0.0, 0.0]])
    hits = [sim.step(np.zeros((1, 2)))[0] for _ in range(8)]
    assert not hits[0] and all(hits[5:])
    assert 8.8 < sim.pos[0, 0] <= 9.0  # held just inside rho = R - 1
    np.testing.assert_allclose(sim.ori[0], [1.0, 0.0, 0.0])  # orientation is kept
