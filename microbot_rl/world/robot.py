"""The microrobot: constant self-propulsion, two steerable rotation rates, Brownian noise.

Paper Eq. 6, in units of the robot radius ``a`` and ``tau = 1 / D_r``::

    dr/dt = v_sp p + v_flow + xi_r                     <xi_r xi_r> = 2 D_t I delta
    dp/dt = (I - p p) . xi_p + w_max (u1 q1 + u2 q2)   <xi_p xi_p> = 2 D_r I delta
    q1 = e_z x p / |e_z x p|,   q2 = p x q1,           u1, u2 in [-1, 1]

In a non-uniform flow (:mod:`microbot_rl.world.flow`) ``v_flow = u(r)`` is the local flow and
the orientation also turns with half the local vorticity, ``dp/dt += (1/2) omega(r) x p``
(Zöttl & Stark, PRL 108, 218104, 2012); both are read at the robot's position at the start of
each sub-step (in a network through the field's piece lookup grid,
:func:`~microbot_rl.world.flow.locate_piece`), and the turn is applied as the exact rotation for
that held ``omega``, after the control turn. A uniform flow has ``omega = 0`` and is integrated
exactly as Eq. 6 alone.

Integration. ``q1, q2`` are computed once per control step ``t_c`` (as in the authors' code).
The control term is then integrated as a rigid rotation of ``p`` at the angular velocity
``Omega = p x w_max (u1 q1 + u2 q2)`` held over the control step: at the start of the step
``Omega x p`` is exactly Eq. 6's control term, ``|p|`` stays 1, and a held ``u1 = +-1`` traces a
circle of radius ``v_sp / w_max``. (An Euler update with ``q1, q2`` frozen would instead make
``p`` creep towards ``q1`` and never turn more than 90 degrees in one control step, while
``w_max t_c`` is 2 rad.) Noise is Euler-Maruyama at the sub-step ``dt``: a Gaussian kick
``sqrt(2 D_t dt) xi`` on ``r``, and on ``p`` the tangential projection of ``sqrt(2 D_r dt) xi``
followed by renormalisation, which gives ``<p(t).p(0)> = exp(-2 D_r t)`` to first order in
``dt``. Self-propulsion moves ``r`` along the chord of each sub-step's turn.

At the pole (``p`` parallel to ``e_z``) ``e_z x p`` vanishes; there ``q1 = e_x x p / |e_x x p|``
(i.e. ``-e_y`` for ``p = +e_z``) so the robot keeps steering.

Collisions: a sub-step that would put the centre inside a padded RBC or outside the padded wall
is undone for the position (the orientation update is kept), the authors' rule applied at every
sub-step rather than once per control step, so no state ever ends inside an obstacle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from microbot_rl.errors import ConfigError, check_range
from microbot_rl.world.flow import UNIFORM, flow_at
from microbot_rl.world.scene import SceneArrays, blocked_points


@dataclass(frozen=True)
class RobotParams:
    """Physical parameters (units: a, tau = 1/D_r). Defaults are the SPEC's.

    :param v_sp: self-propulsion speed (a/tau); 100 a/tau = 2 a per control step
    :param w_max: maximum rotation rate (rad/tau); ``v_sp / w_max`` is the turning radius (a)
    :param t_c: control interval (tau)
    :param dt: integration sub-step (tau); must divide ``t_c``
    :param d_t: translational diffusivity (a^2/tau); 1.33 for a = 0.5 µm in blood plasma
    :param d_r: rotational diffusivity (1/tau)
    :param noise: Brownian noise on (evaluation) or off (training)
    :param flow: uniform external flow velocity (a/tau), lab frame (``world.flow`` sets others)
    """

    v_sp: float = 100.0
    w_max: float = 100.0
    t_c: float = 0.02
    dt: float = 0.001
    d_t: float = 1.33
    d_r: float = 1.0
    noise: bool = True
    flow: tuple[float, float, float] = field(default=(0.0, 0.0, 0.0))

    def __post_init__(self) -> None:
        check_range("physics.v_sp", self.v_sp, 0.0)
        check_range("physics.w_max", self.w_max, 0.0)
        check_range("physics.t_c", self.t_c, 0.0, 10.0, low_inclusive=False)
        check_range("physics.dt", self.dt, 0.0, self.t_c, low_inclusive=False)
        ratio = self.t_c / self.dt
        if abs(ratio - round(ratio)) > 1e-6 * ratio:
            raise ConfigError("physics.dt", self.dt, f"t_c / k for a whole k (t_c = {self.t_c})")
        check_range("physics.d_t", self.d_t, 0.0)
        check_range("physics.d_r", self.d_r, 0.0)
        if len(self.flow) != 3:
            raise ConfigError("physics.flow", self.flow, "three numbers (a/tau)")
        for i, v in enumerate(self.flow):
            check_range(f"physics.flow[{i}]", v)
        object.__setattr__(self, "flow", tuple(float(v) for v in self.flow))

    @property
    def n_substeps(self) -> int:
        """Integration sub-steps per control step."""
        return round(self.t_c / self.dt)

    @property
    def step_length(self) -> float:
        """Distance self-propulsion covers in one control step (a)."""
        return self.v_sp * self.t_c

    @property
    def turning_radius(self) -> float:
        """Radius of the circle traced at full steering, ``v_sp / w_max`` (a)."""
        return math.inf if self.w_max == 0 else self.v_sp / self.w_max


@njit(cache=True, _nrt=False)
def steering_frame(px: float, py: float, pz: float):
    """``q1 = e_z x p / |e_z x p|`` and ``q2 = p x q1`` (``e_x`` replaces ``e_z`` at the pole)."""
    ax, ay = -py, px  # e_z x p = (-py, px, 0)
    n = math.sqrt(ax * ax + ay * ay)
    if n > 1e-9:
        q1x, q1y, q1z = ax / n, ay / n, 0.0
    else:  # e_x x p = (0, -pz, py)
        n = math.sqrt(pz * pz + py * py)
        q1x, q1y, q1z = 0.0, -pz / n, py / n
    q2x = py * q1z - pz * q1y
    q2y = pz * q1x - px * q1z
    q2z = px * q1y - py * q1x
    return q1x, q1y, q1z, q2x, q2y, q2z


@njit(cache=True)
def frames(ori: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Steering frames of a batch: ``q1, q2`` arrays of shape ``(N, 3)``."""
    n = ori.shape[0]
    q1 = np.empty((n, 3))
    q2 = np.empty((n, 3))
    for b in range(n):
        f = steering_frame(ori[b, 0], ori[b, 1], ori[b, 2])
        q1[b, 0], q1[b, 1], q1[b, 2] = f[0], f[1], f[2]
        q2[b, 0], q2[b, 1], q2[b, 2] = f[3], f[4], f[5]
    return q1, q2


@njit(cache=True, _nrt=False)
def _turn_with_vorticity(px: float, py: float, pz: float, wx: float, wy: float, wz: float, dt: float):
    """``p`` rotated rigidly by ``dt`` at the angular velocity ``omega / 2`` (Rodrigues): the
    exact step of ``dp/dt = (1/2) omega x p`` for a held ``omega``, so ``|p|`` stays 1."""
    w = math.sqrt(wx * wx + wy * wy + wz * wz)
    if w == 0.0:
        return px, py, pz
    kx, ky, kz = wx / w, wy / w, wz / w
    c, s = math.cos(0.5 * w * dt), math.sin(0.5 * w * dt)
    kp = kx * px + ky * py + kz * pz
    return (
        px * c + (ky * pz - kz * py) * s + kx * kp * (1.0 - c),
        py * c + (kz * px - kx * pz) * s + ky * kp * (1.0 - c),
        pz * c + (kx * py - ky * px) * s + kz * kp * (1.0 - c),
    )


@njit(cache=True)
def advance(
    sa: SceneArrays,
    pos: np.ndarray,
    ori: np.ndarray,
    act: np.ndarray,
    noise: np.ndarray,
    v_sp: float,
    w_max: float,
    dt: float,
    n_sub: int,
    flow_kind: int,
    flow: np.ndarray,
    sig_t: float,
    sig_r: float,
    collided: np.ndarray,
) -> None:
    """Advance every robot of the batch by one control step, in place.

    :param pos, ori: ``(N, 3)`` positions (a) and unit orientations
    :param act: ``(N, 2)`` controls ``u1, u2``, clipped to ``[-1, 1]``
    :param noise: ``(N, n_sub, 6)`` standard normals (translation, rotation), or ``(0, 0, 6)``
        for no noise
    :param flow_kind, flow: the flow field's kind and parameters (:func:`~microbot_rl.world.flow.flow_at`),
        evaluated at each robot's position at the start of every sub-step
    :param sig_t, sig_r: ``sqrt(2 D_t dt)`` and ``sqrt(2 D_r dt)``
    :param collided: ``(N,)`` out: whether any sub-step was undone by a collision
    """
    n = pos.shape[0]
    noisy = noise.shape[0] > 0
    axis = np.empty((n, 3))
    cos_s = np.empty(n)
    sin_s = np.empty(n)
    for b in range(n):
        px, py, pz = ori[b, 0], ori[b, 1], ori[b, 2]
        q1x, q1y, q1z, q2x, q2y, q2z = steering_frame(px, py, pz)
        u1 = min(1.0, max(-1.0, act[b, 0]))
        u2 = min(1.0, max(-1.0, act[b, 1]))
        wx = w_max * (u1 * q1x + u2 * q2x)
        wy = w_max * (u1 * q1y + u2 * q2y)
        wz = w_max * (u1 * q1z + u2 * q2z)
        # Omega = p x w, held over the control step; |Omega| = |w| since w is normal to p.
        ox = py * wz - pz * wy
        oy = pz * wx - px * wz
        oz = px * wy - py * wx
        om = math.sqrt(ox * ox + oy * oy + oz * oz)
        if om > 0.0:
            axis[b, 0], axis[b, 1], axis[b, 2] = ox / om, oy / om, oz / om
        else:
            axis[b, 0], axis[b, 1], axis[b, 2] = 0.0, 0.0, 1.0
        cos_s[b] = math.cos(om * dt)
        sin_s[b] = math.sin(om * dt)
        collided[b] = False
    trial = np.empty((n, 3))
    hit = np.empty(n, dtype=np.bool_)
    for k in range(n_sub):
        for b in range(n):
            px, py, pz = ori[b, 0], ori[b, 1], ori[b, 2]
            kx, ky, kz = axis[b, 0], axis[b, 1], axis[b, 2]
            c, s = cos_s[b], sin_s[b]
            # Rodrigues rotation of p about the held axis.
            kp = kx * px + ky * py + kz * pz
            rx = px * c + (ky * pz - kz * py) * s + kx * kp * (1.0 - c)
            ry = py * c + (kz * px - kx * pz) * s + ky * kp * (1.0 - c)
            rz = pz * c + (kx * py - ky * px) * s + kz * kp * (1.0 - c)
            if flow_kind == UNIFORM:
                ux, uy, uz = flow[0], flow[1], flow[2]
            else:
                ux, uy, uz, wx, wy, wz = flow_at(flow_kind, flow, pos[b, 0], pos[b, 1], pos[b, 2])
                rx, ry, rz = _turn_with_vorticity(rx, ry, rz, wx, wy, wz, dt)
            # Propel along the chord of the turn: full steering then traces the circle of
            # radius v_sp / w_max (to O(dt^2)), not one shifted by half a sub-step.
            mx, my, mz = px + rx, py + ry, pz + rz
            mn = math.sqrt(mx * mx + my * my + mz * mz)
            if mn > 0.0:
                mx, my, mz = mx / mn, my / mn, mz / mn
            tx = pos[b, 0] + (v_sp * mx + ux) * dt
            ty = pos[b, 1] + (v_sp * my + uy) * dt
            tz = pos[b, 2] + (v_sp * mz + uz) * dt
            if noisy:
                tx += sig_t * noise[b, k, 0]
                ty += sig_t * noise[b, k, 1]
                tz += sig_t * noise[b, k, 2]
                gx, gy, gz = noise[b, k, 3], noise[b, k, 4], noise[b, k, 5]
                gp = gx * px + gy * py + gz * pz
                rx += sig_r * (gx - gp * px)
                ry += sig_r * (gy - gp * py)
                rz += sig_r * (gz - gp * pz)
            norm = math.sqrt(rx * rx + ry * ry + rz * rz)
            ori[b, 0], ori[b, 1], ori[b, 2] = rx / norm, ry / norm, rz / norm
            trial[b, 0], trial[b, 1], trial[b, 2] = tx, ty, tz
        blocked_points(sa, trial, hit)
        for b in range(n):
            if hit[b]:
                collided[b] = True
            else:
                pos[b, 0], pos[b, 1], pos[b, 2] = trial[b, 0], trial[b, 1], trial[b, 2]
