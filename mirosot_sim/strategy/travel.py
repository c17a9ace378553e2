"""Travel-time estimates for the decision layer: how long a robot needs to reach a target pose
at a hit speed along the paper's plan (seconds). Used to choose who goes to the ball.

The estimate is the planner's own: the Fig. 5 polygon (d1, d2) and the maximum allowable
velocity profile (Eqs. 13, 14, 19) timed by Eq. (12), on a coarse uniform grid of u (ranking two
robots needs no figure to the millisecond, and the selection runs for every field player).

It gives what ``planning.plan.run_profile`` gives on that grid, to the last bit, but only the
two numbers the selection needs (the time at S and the arrival margin): the grid's powers of u
are computed once, and nothing else is (no curve object, arc lengths, samples or profile
arrays).
"""

from __future__ import annotations

import math

import numpy as np

from mirosot_sim.config import Config, PlannerConfig
from mirosot_sim.planning import Limits, cubic_control_points, paper_sides
from mirosot_sim.planning.bezier import TINY, power_rows
from mirosot_sim.planning.velocity import backward_min_pass, forward_pass, pass_tables
from mirosot_sim.strategy.base import RobotView

#: Samples along u for a travel-time estimate.
ESTIMATE_SAMPLES = 24
UNIFORM_U = np.linspace(0.0, 1.0, ESTIMATE_SAMPLES)
#: Added per m/s of missed arrival speed (s): a plan that cannot hit at vs is worth less.
SHORTFALL_PENALTY_S_PER_MPS = 1.0

# The cubic's dB/du and d²B/du² in the power basis (Eq. 4): coefficient rows from the control
# points P, Q, R, S (as ``bezier._basis_matrices(3)``).
_D1_BASIS = np.array([[-3.0, 3.0, 0.0, 0.0], [6.0, -12.0, 6.0, 0.0], [-3.0, 9.0, -9.0, 3.0]])
_D2_BASIS = np.array([[6.0, -12.0, 6.0, 0.0], [-6.0, 18.0, -18.0, 6.0]])


def _grid_powers() -> tuple[np.ndarray, np.ndarray]:
    """Powers of u at the samples then the interval midpoints (Simpson's rule), and the interval
    widths in u, computed as ``sample_curve`` does."""
    n = ESTIMATE_SAMPLES
    both = np.empty(2 * n - 1)
    both[:n] = UNIFORM_U
    mid = both[n:]
    np.add(UNIFORM_U[1:], UNIFORM_U[:-1], out=mid)
    mid *= 0.5
    powers = power_rows(both, 3)
    du = UNIFORM_U[1:] - UNIFORM_U[:-1]
    for a in (powers, du):
        a.setflags(write=False)
    return powers, du


_POWERS, _DU = _grid_powers()
_D1_POWERS = _POWERS[:3]  # u^0..u^2 at samples and midpoints, for dB/du
_D2_POWERS = _POWERS[:2, :ESTIMATE_SAMPLES]  # u^0, u^1 at the samples, for d²B/du²

_limits_cache: tuple[PlannerConfig, Limits] | None = None


def _limits(planner: PlannerConfig) -> Limits:
    """The planner's limits, built once per planner config (a match has one)."""
    global _limits_cache
    if _limits_cache is None or _limits_cache[0] is not planner:
        _limits_cache = (planner, Limits.from_config(planner))
    return _limits_cache[1]


def travel_time(
    robot: RobotView, target: tuple[float, float, float], vs: float, config: Config
) -> float:
    """Seconds for ``robot`` to reach ``target`` (x, y, theta2) at ``vs`` along a `paper` plan."""
    limits = _limits(config.planner)
    v0 = min(max(robot.speed, 0.0), limits.vmax)
    p, s = (robot.x, robot.y), (target[0], target[1])
    if math.hypot(s[0] - p[0], s[1] - p[1]) < 1e-3:
        return 0.0
    vs = min(vs, limits.vmax)
    d1, d2, _ = paper_sides(p, robot.theta, s, target[2], v0, vs, limits)  # Fig. 5
    cp = cubic_control_points(p, robot.theta, s, target[2], d1, d2)  # Eqs. 6-7
    time_s, arrival_margin = profile_time(cp, v0, vs, limits)
    shortfall = max(0.0, -arrival_margin)
    return time_s + SHORTFALL_PENALTY_S_PER_MPS * shortfall


def profile_time(cp: np.ndarray, v0: float, vs: float, limits: Limits) -> tuple[float, float]:
    """Travel time (s) of the maximum allowable profile on the cubic with control points ``cp``
    (4 x 2, m) sampled at UNIFORM_U, and its arrival margin (m/s, the forward pass at S minus
    vs): ``run_profile(BezierCurve(cp), v0, vs, limits, ESTIMATE_SAMPLES, u=UNIFORM_U)``'s
    ``travel_time`` and ``arrival_margin``, by the same operations (``sample_curve``,
    ``pass_tables``, the passes and ``travel_times``) minus what they do not need."""
    n = ESTIMATE_SAMPLES
    d1 = (_D1_BASIS @ cp).T @ _D1_POWERS  # dB/du at the samples, then the midpoints
    d2 = (_D2_BASIS @ cp).T @ _D2_POWERS  # d²B/du² at the samples
    speed_all = np.hypot(d1[0], d1[1])
    speed = speed_all[:n]
    ds = speed_all[n:] * 4.0
    ds += speed[:-1]
    ds += speed[1:]
    ds *= _DU
    ds *= 1.0 / 6.0  # Eq. (10), Simpson's rule on each interval
    kappa = d1[0, :n] * d2[1]
    kappa -= d1[1, :n] * d2[0]
    den = speed * speed
    den *= speed
    np.maximum(den, TINY, out=den)
    kappa /= den  # Eq. (5)

    tables = pass_tables(ds, kappa, limits)  # Eqs. (13, 14, 19)
    caps = tables.cap2
    fwd = forward_pass(min(v0 * v0, caps[0]), tables)
    w, _ = backward_min_pass(min(vs * vs, caps[-1]), fwd, tables)

    # Eq. (12) summed from P, as travel_times: an interval of some length with v = 0 at both
    # ends (a stop inside the path) takes for ever
    v = [math.sqrt(x) for x in w]
    time_s = 0.0
    for dsi, a, b in zip(ds.tolist(), v, v[1:], strict=False):
        vsum = b + a
        time_s += 2.0 * dsi / vsum if vsum != 0.0 else (math.inf if dsi > 0.0 else 0.0)
    return time_s, math.sqrt(fwd[-1]) - vs
