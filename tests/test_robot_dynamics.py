"""Physical laws of the robot model (paper Eq. 6), not only that the code runs."""

import math

import numpy as np
import pytest

from microbot_rl import ConfigError, FreeSpace, RobotParams, Scene, Simulator
from microbot_rl.world.robot import frames


def run(sim: Simulator, actions: np.ndarray, steps: int) -> np.ndarray:
    traj = [sim.pos.copy()]
    for _ in range(steps):
        sim.step(actions)
        traj.append(sim.pos.copy())
    return np.array(traj)


def free_sim(n=1, seed=0, **params) -> Simulator:
    return Simulator(Scene(FreeSpace()), RobotParams(**params), n_robots=n, seed=seed)


def test_no_noise_no_steering_is_a_straight_line_at_v_sp():
    sim = free_sim(noise=False)
    p0 = np.array([[0.3, -0.4, 0.5]])
    sim.reset([[1.0, 2.0, 3.0]], p0)
    traj = run(sim, np.zeros((1, 2)), 10)
    unit = p0[0] / np.linalg.norm(p0[0])
    expected = np.array([1.0, 2.0, 3.0]) + np.arange(11)[:, None] * 2.0 * unit
    np.testing.assert_allclose(traj[:, 0], expected, atol=1e-9)  # 2 a per control step


@pytest.mark.parametrize("u1, w_max", [(1.0, 100.0), (-1.0, 100.0), (1.0, 50.0), (1.0, 25.0)])
def test_full_steering_traces_a_circle_of_radius_v_sp_over_w_max(u1, w_max):
    sim = free_sim(noise=False, w_max=w_max)
    sim.reset([[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]])
    traj = run(sim, np.array([[u1, 0.0]]), 40)[:, 0]
    radius = 100.0 / w_max
    # u1 > 0 turns p towards q1 = e_z x e_x = +e_y: centre at (0, +R, 0).
    centre = np.array([0.0, math.copysign(radius, u1), 0.0])
    np.testing.assert_allclose(np.linalg.norm(traj - centre, axis=1), radius, rtol=2e-3)
    np.testing.assert_allclose(traj[:, 2], 0.0, atol=1e-12)


def test_out_of_plane_steering_pitches_towards_e_z():
    """u2 = +1 turns p towards q2, whose z component |e_z x p| is never negative: the robot
    climbs on an arc of radius v_sp / w_max, then hovers around the pole while rising."""
    sim = free_sim(noise=False)
    sim.reset([[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]])
    traj = run(sim, np.array([[0.0, 1.0]]), 30)[:, 0]
    np.testing.assert_allclose(traj[:, 1], 0.0, atol=1e-9)
    # First control step: 2 rad of the circle of radius 1 about (0, 0, 1) in the xz plane.
    np.testing.assert_allclose(traj[1], [math.sin(2.0), 0.0, 1.0 - math.cos(2.0)], atol=2e-3)
    assert np.all(np.diff(traj[1:, 2]) > 0)


def test_uniform_flow_drifts_v_flow_t():
    sim = free_sim(noise=False, v_sp=0.0, flow=(5.0, -2.0, 1.0))
    sim.reset([[0.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    traj = run(sim, np.array([[1.0, -1.0]]), 25)
    t = 25 * 0.02
    np.testing.assert_allclose(traj[-1, 0], np.array([5.0, -2.0, 1.0]) * t, atol=1e-9)


def test_orientation_stays_unit_after_every_step():
    sim = free_sim(n=64, seed=3, noise=True)
    rng = np.random.default_rng(0)
    sim.reset(np.zeros((64, 3)), rng.normal(size=(64, 3)))
    for _ in range(50):
        sim.step(rng.uniform(-1, 1, (64, 2)))
        np.testing.assert_allclose(np.linalg.norm(sim.ori, axis=1), 1.0, atol=1e-12)


def test_same_seed_same_trajectory_bit_for_bit_different_seed_differs():
    def traj(seed):
        sim = free_sim(n=8, seed=seed)
        sim.reset(np.zeros((8, 3)), np.tile([0.0, 0.0, 1.0], (8, 1)))
        return run(sim, np.full((8, 2), 0.3), 20), sim.ori.copy()

    (a, oa), (b, ob), (c, _) = traj(7), traj(7), traj(8)
    assert np.array_equal(a, b) and np.array_equal(oa, ob)
    assert not np.allclose(a, c)


def test_pole_gives_finite_steerable_motion():
    q1, q2 = frames(np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]))
    assert np.all(np.isfinite(q1)) and np.all(np.isfinite(q2))
    np.testing.assert_allclose(np.linalg.norm(q1, axis=1), 1.0)
    np.testing.assert_allclose(np.einsum("ij,ij->i", q1, [[0, 0, 1], [0, 0, -1]]), 0.0)
    sim = free_sim(noise=False)
    sim.reset([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]])
    sim.step(np.array([[1.0, 0.0]]))
    assert np.all(np.isfinite(sim.pos)) and np.all(np.isfinite(sim.ori))
    assert sim.ori[0, 2] < 0.99  # it turned away from the pole


def test_frame_is_right_handed_orthonormal(rng):
    p = rng.normal(size=(200, 3))
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    q1, q2 = frames(p)
    np.testing.assert_allclose(np.cross(p, q1), q2, atol=1e-12)
    np.testing.assert_allclose(q1[:, 2], 0.0, atol=1e-12)  # q1 = e_z x p is horizontal
    np.testing.assert_allclose(np.einsum("ij,ij->i", p, q1), 0.0, atol=1e-12)


N_STAT = 4000


def brownian_ensemble(v_sp: float, steps: int, seed: int = 5):
    sim = free_sim(n=N_STAT, seed=seed, v_sp=v_sp, noise=True)
    rng = np.random.default_rng(seed + 1)
    p0 = rng.normal(size=(N_STAT, 3))
    sim.reset(np.zeros((N_STAT, 3)), p0)
    p0 = sim.ori.copy()
    zero = np.zeros((N_STAT, 2))
    out = []
    for _ in range(steps):
        sim.step(zero)
        out.append((np.sum(sim.pos**2, axis=1), np.einsum("ij,ij->i", sim.ori, p0)))
    return out


def test_passive_msd_is_6_d_t_t_and_orientation_decorrelates_as_exp_minus_2_d_r_t():
    out = brownian_ensemble(v_sp=0.0, steps=50)
    for n in (5, 25, 50):
        t = n * 0.02
        sq, dot = out[n - 1]
        msd, err = sq.mean(), sq.std() / math.sqrt(N_STAT)
        assert abs(msd - 6 * 1.33 * t) < 4 * err, (t, msd, 6 * 1.33 * t)
        c, cerr = dot.mean(), dot.std() / math.sqrt(N_STAT)
        assert abs(c - math.exp(-2 * t)) < 4 * cerr + 2e-3, (t, c, math.exp(-2 * t))


def test_active_brownian_msd():
    """MSD = 6 D_t t + 2 v^2 tau_r^2 (t / tau_r - 1 + exp(-t / tau_r)), tau_r = 1 / (2 D_r)."""
    v = 10.0
    out = brownian_ensemble(v_sp=v, steps=75, seed=9)
    tau_r = 0.5
    for n in (10, 40, 75):
        t = n * 0.02
        sq = out[n - 1][0]
        theory = 6 * 1.33 * t + 2 * v**2 * tau_r**2 * (t / tau_r - 1 + math.exp(-t / tau_r))
        assert abs(sq.mean() - theory) < 4 * sq.std() / math.sqrt(N_STAT), (t, sq.mean(), theory)


@pytest.mark.parametrize(
    "field, kwargs",
    [
        ("physics.v_sp", {"v_sp": -1.0}),
        ("physics.w_max", {"w_max": float("nan")}),
        ("physics.dt", {"dt": 0.03}),
        ("physics.dt", {"dt": 0.0007}),
        ("physics.t_c", {"t_c": 0.0}),
        ("physics.d_t", {"d_t": -0.1}),
        ("physics.flow", {"flow": (1.0, 2.0)}),
    ],
)
def test_bad_physics_names_the_field(field, kwargs):
    with pytest.raises(ConfigError, match=field.replace(".", r"\.")) as e:
        RobotParams(**kwargs)
    assert e.value.field == field


@pytest.mark.parametrize(
    "pos, ori, match",
    [
        ([[np.nan, 0.0, 0.0]], [[1.0, 0.0, 0.0]], "position of robot 0"),
        ([[0.0, np.inf, 0.0]], [[1.0, 0.0, 0.0]], "position of robot 0"),
        ([[0.0, 0.0, 0.0]], [[np.nan, 1.0, 0.0]], "orientation of robot 0"),
        ([[0.0, 0.0, 0.0]], [[1.0, -np.inf, 0.0]], "orientation of robot 0"),
        ([[0.0, 0.0, 0.0]], [[0.0, 0.0, 0.0]], "orientation of robot 0 is the zero vector"),
    ],
)
def test_reset_refuses_non_finite_or_zero_states(pos, ori, match):
    sim = free_sim()
    with pytest.raises(ValueError, match=match) as e:
        sim.reset(pos, ori)
    assert not isinstance(e.value, ConfigError)  # call arguments, not config keys


def test_reset_refuses_a_blocked_start(r25_scene):
    sim = Simulator(r25_scene, RobotParams(noise=False), n_robots=2)
    with pytest.raises(ValueError, match=r"start position .* of robot 1 is blocked"):
        sim.reset([[0.0, 0.0, 50.0], [30.0, 0.0, 50.0]], [[1.0, 0.0, 0.0]] * 2)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_step_refuses_non_finite_actions_and_keeps_the_state(bad):
    sim = free_sim(n=2, noise=False)
    sim.reset(np.zeros((2, 3)), [[1.0, 0.0, 0.0]] * 2)
    with pytest.raises(ValueError, match=r"action of robot 1 is \[0\.0, (nan|inf|-inf)\]"):
        sim.step(np.array([[0.0, 0.0], [0.0, bad]]))
    np.testing.assert_array_equal(sim.pos, 0.0)
    np.testing.assert_array_equal(sim.ori, [[1.0, 0.0, 0.0]] * 2)
    sim.step(np.array([[5.0, -5.0], [0.0, 0.0]]))  # finite but out of range: clipped
    assert np.all(np.isfinite(sim.pos)) and np.allclose(np.linalg.norm(sim.ori, axis=1), 1.0)


def test_reset_copies_the_starts():
    starts = np.zeros((1, 3))
    sim = free_sim(noise=False)
    sim.reset(starts, [[1.0, 0.0, 0.0]])
    sim.step(np.zeros((1, 2)))
    np.testing.assert_array_equal(starts, 0.0)


def test_simulator_batch_size_is_an_argument_not_a_config_key():
    with pytest.raises(ValueError, match="Simulator: n_robots = 0") as e:
        free_sim(n=0)
    assert not isinstance(e.value, ConfigError)
