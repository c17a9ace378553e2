"""Trajectory tracking and pose control of one differential-drive robot, in plain floats.

Units: positions m, angles rad (counter-clockwise from +x, wrapped to [-pi, pi)), linear speeds
m/s, angular speeds rad/s, times s. A pose is a sequence x, y, theta. Each function works on one
robot: the match runs them robot by robot each camera tick (for a handful of robots numpy's
per-call overhead would cost more than the arithmetic).

1. :func:`track_one`: the reference pose seen from the robot (Kanayama et al. 1990, Eq. 3),
   e_x ahead, e_y to the left, e_theta, then (v, omega) from that error and the reference
   velocities (v_r, omega_r)::

       v     = v_r cos(e_theta) + K_x e_x
       omega = omega_r + v_r K_y e_y + K_theta sin(e_theta)

   with the gains of ``ControlConfig`` (K_x 1/s, K_y 1/m^2, K_theta 1/s). Kanayama writes the
   last term ``v_r K_theta sin(e_theta)`` (K_theta in 1/m); the form with K_theta in 1/s keeps
   turning the robot onto the path when v_r is small. The Lyapunov function
   V = (e_x^2 + e_y^2) / 2 + (1 - cos e_theta) / K_y still gives
   dV/dt = -K_x e_x^2 - (K_theta / K_y) sin^2(e_theta) <= 0, for either sign of v_r. Near the
   path the cross-track error obeys e_y'' + K_theta e_y' + K_y v_r^2 e_y = 0.
2. :func:`wheels_one`: left/right wheel surface speeds v -/+ omega * track / 2; when one
   exceeds the wheel limit both are scaled by the same factor, which keeps the curvature
   omega / v (the robot stays on the commanded arc, only slower).
3. :func:`go_to_pose_one`: "go to this pose and stop" without a planned path (scripted
   commands, goalkeeper shuffles): the Lyapunov steering law of Aicardi et al. (1995), driving
   backwards when the target is behind, with speed and stopping-distance limits, a final turn
   on the spot inside the position tolerance, and exactly zero once the pose is reached.
4. :func:`limit_change`: a speed kept within one tick's change of the last one (the
   acceleration limits of the pose controller and of the pilot's traction shaping).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from mirosot_sim.config.schema import Config, ControlConfig
from mirosot_sim.geometry import angle_diff, wrap_angle

PI = math.pi
HALF_PI = 0.5 * math.pi


def track_one(
    reference: Sequence[float],
    v_ref_mps: float,
    omega_ref_rad_s: float,
    pose: Sequence[float],
    gains: ControlConfig,
) -> tuple[float, float]:
    """(v, omega) in m/s, rad/s that bring a robot at ``pose`` onto its ``reference`` pose
    moving at (``v_ref_mps``, ``omega_ref_rad_s``) (module doc, item 1)."""
    x, y, theta = pose
    dx, dy = reference[0] - x, reference[1] - y
    c, s = math.cos(theta), math.sin(theta)
    e_x, e_y = c * dx + s * dy, c * dy - s * dx  # Eq. 3: the error in the robot frame
    e_theta = wrap_angle(reference[2] - theta)
    v = v_ref_mps * math.cos(e_theta) + gains.tracking_gain_x * e_x
    omega = (
        omega_ref_rad_s
        + v_ref_mps * gains.tracking_gain_y * e_y
        + gains.tracking_gain_theta * math.sin(e_theta)
    )
    return v, omega


def wheels_one(
    v_mps: float, omega_rad_s: float, wheel_track_m: float, max_wheel_speed_mps: float
) -> tuple[float, float, float, float]:
    """(left, right, v, omega): wheel surface speeds (m/s) for the body speeds (m/s, rad/s),
    and the body speeds they give, all scaled by one factor to the wheel limit (curvature kept;
    module doc, item 2)."""
    half_track = 0.5 * wheel_track_m
    left, right = v_mps - omega_rad_s * half_track, v_mps + omega_rad_s * half_track
    peak = max(abs(left), abs(right))
    scale = max_wheel_speed_mps / peak if peak > max_wheel_speed_mps else 1.0
    return left * scale, right * scale, v_mps * scale, omega_rad_s * scale


def limit_change(value: float, previous: float, max_change: float) -> float:
    """``value`` kept within ``max_change`` of ``previous`` (one tick's acceleration limit)."""
    return min(max(value, previous - max_change), previous + max_change)


#: Below this speed (m/s) the lateral-acceleration cap on omega is not applied (turning on the
#: spot needs no lateral force).
MIN_SPEED_FOR_LATERAL_CAP_MPS = 0.2
#: Share of the wheels' traction the controller may spend on yaw acceleration.
YAW_TRACTION_SHARE = 0.6


@dataclass(frozen=True, slots=True)
class Traction:
    """What the wheels' friction allows a robot in one camera tick: a change of forward speed
    of ``dv_mps`` (a_tMax dt), a lateral acceleration |v omega| of ``ar_max_mps2``, a change of
    turn rate of ``dw_rad_s`` (the wheels' differential traction, YAW_TRACTION_SHARE of
    2 mu g / track, times dt)."""

    dv_mps: float
    ar_max_mps2: float
    dw_rad_s: float

    @classmethod
    def of(cls, config: Config) -> Traction:
        dt = 1.0 / config.physics.camera_rate_hz
        mu_g = config.robot.ground_friction * config.physics.gravity_mps2
        max_yaw_accel = YAW_TRACTION_SHARE * 2.0 * mu_g / config.robot.wheel_track_m
        return cls(config.planner.at_max_mps2 * dt, config.planner.ar_max_mps2, max_yaw_accel * dt)


def within_traction(
    v: float, omega: float, last_v: float, last_omega: float, traction: Traction
) -> tuple[float, float]:
    """Body speeds (m/s, rad/s) shaped to what the wheels' friction allows in one tick from
    (``last_v``, ``last_omega``): tangential change within a_tMax, lateral acceleration
    |v omega| within a_rMax, yaw acceleration within the wheels' differential traction. The
    tracking corrections otherwise ask for more than mu*g on a tight turn and the robot skids
    off its path (the pilot's tracking and the envs' ``velocity`` actions alike)."""
    v = limit_change(v, last_v, traction.dv_mps)
    cap = traction.ar_max_mps2 / max(abs(v), MIN_SPEED_FOR_LATERAL_CAP_MPS)
    omega = min(max(omega, -cap), cap)
    return v, limit_change(omega, last_omega, traction.dw_rad_s)


@dataclass(frozen=True, slots=True)
class PoseControl:
    """Limits and gains of :func:`go_to_pose_one` (units in the names)."""

    max_speed_mps: float = 1.0
    max_omega_rad_s: float = 10.0
    max_accel_mps2: float = 2.0  # the tangential traction limit of the planner (at_max)
    max_angular_accel_rad_s2: float = 60.0
    distance_gain_1_s: float = 3.0  # gamma of Aicardi et al.: v = gamma cos(alpha) rho
    bearing_gain_1_s: float = 6.0  # k: turns the robot towards the target
    heading_weight: float = 1.0  # h: weight of the final heading against the bearing
    turn_gain_1_s: float = 8.0  # turning on the spot inside the position tolerance
    position_tolerance_m: float = 0.005
    heading_tolerance_rad: float = math.radians(1.0)
    allow_reverse: bool = True


DEFAULT_POSE_CONTROL = PoseControl()


def go_to_pose_one(
    pose: Sequence[float], goal: Sequence[float], settings: PoseControl, speed_limit: float
) -> tuple[float, float]:
    """(v, omega) in m/s, rad/s that bring a robot at ``pose`` to the ``goal`` pose and stop
    it there, at most ``speed_limit`` (m/s). Steps:

    1. rho, the distance to the target, and alpha, the target's bearing from the robot's heading;
       when |alpha| > pi/2 (target behind) and reversing is allowed, the robot's back is its
       front: heading and target heading turned by pi, v negated.
    2. Aicardi et al. (1995): v = gamma cos(alpha) rho (not below zero),
       omega = k alpha + (v / rho) sinc(alpha) (alpha + h phi), with phi the angle of the line of
       sight from the target's heading; V = (rho^2 + alpha^2 + h phi^2) / 2 then decreases as
       dV/dt = -(v / rho) cos(alpha) rho^2 - k alpha^2.
    3. Both scaled together (same arc) to ``speed_limit``, to the stopping speed
       sqrt(2 a_max rho), and to max_omega_rad_s.
    4. Inside the position tolerance: v = 0, turn on the spot; inside both tolerances: (0, 0).

    The caller limits the change per tick (:func:`limit_change` with ``max_accel_mps2`` and
    ``max_angular_accel_rad_s2``) against the command actually applied last tick.
    """
    x, y, theta = pose
    gx, gy, g_theta = goal
    dx, dy = gx - x, gy - y
    rho = math.hypot(dx, dy)
    if rho <= settings.position_tolerance_m:  # arrived: turn on the spot, then stop
        heading_error = angle_diff(g_theta, theta)
        if abs(heading_error) <= settings.heading_tolerance_rad:
            return 0.0, 0.0
        turn_cap = min(
            settings.max_omega_rad_s,
            math.sqrt(2.0 * settings.max_angular_accel_rad_s2 * abs(heading_error)),
        )
        return 0.0, min(max(settings.turn_gain_1_s * heading_error, -turn_cap), turn_cap)

    line_of_sight = math.atan2(dy, dx)
    alpha = angle_diff(line_of_sight, theta)
    goal_heading = g_theta
    direction = 1.0
    if settings.allow_reverse and abs(alpha) > HALF_PI:  # target behind: back first
        direction = -1.0
        alpha = wrap_angle(alpha + PI)
        goal_heading = g_theta + PI
    phi = angle_diff(line_of_sight, goal_heading)

    # v / rho, never negative: a target still behind a robot that may not reverse is first
    # turned towards (the Lyapunov decrease holds with any v >= 0 in the cancelling term)
    speed_per_distance = settings.distance_gain_1_s * max(math.cos(alpha), 0.0)
    v = speed_per_distance * rho
    sinc = math.sin(alpha) / alpha if alpha != 0.0 else 1.0
    omega = settings.bearing_gain_1_s * alpha + speed_per_distance * sinc * (
        alpha + settings.heading_weight * phi
    )
    speed_cap = min(speed_limit, math.sqrt(2.0 * settings.max_accel_mps2 * rho))
    scale = min(
        1.0,
        speed_cap / max(abs(v), 1e-300),
        settings.max_omega_rad_s / max(abs(omega), 1e-300),
    )
    return direction * v * scale, omega * scale
