"""Travel-time estimates: how long a robot needs to reach a target pose at a hit speed along the
paper's plan (seconds). Used to choose who goes to the ball and to time a strike's meeting.

The estimate is the planner's own: the Fig. 5 polygon (d1, d2) and the maximum allowable
velocity profile (Eqs. 13, 14, 19) timed by Eq. (12), on a coarse uniform grid of u (ranking two
robots needs no figure to the millisecond, and the selection runs for every field player).

It gives what ``planning.chain.run_profile`` gives on that grid, to the last bit, by the same
functions (the sampling arithmetic and the velocity passes), but only the two numbers the
selection needs (the time at S and the arrival margin): the grid's powers of u are computed
once, no curve object, samples or profile arrays are built, and Eq. (12) is summed in floats
(the copy of ``velocity.travel_times`` that the tests pin to it bit for bit).
"""

from __future__ import annotations

import math

import numpy as np

from mirosot_sim.config import Config
from mirosot_sim.planning import Limits, cubic_control_points, paper_sides
from mirosot_sim.planning.bezier import arc_and_curvature, basis_matrices, sample_grid
from mirosot_sim.planning.velocity import max_allowable_squares, pass_tables
from mirosot_sim.strike.model import Mover

#: Samples along u for a travel-time estimate.
ESTIMATE_SAMPLES = 24
UNIFORM_U = np.linspace(0.0, 1.0, ESTIMATE_SAMPLES)
#: Added per m/s of missed arrival speed (s): a plan that cannot hit at vs is worth less.
SHORTFALL_PENALTY_S_PER_MPS = 1.0

_, _D1_BASIS, _D2_BASIS = basis_matrices(3)  # control points -> dB/du, d²B/du² (Eq. 4)
_GRID = sample_grid(UNIFORM_U, 3)


def travel_time(
    robot: Mover, target: tuple[float, float, float], vs: float, config: Config
) -> float:
    """Seconds for ``robot`` to reach ``target`` (x, y, theta2) at ``vs`` along a `paper` plan."""
    limits = Limits.from_config(config.planner)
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
    ``duration`` and ``arrival_margin``, by the same operations (``sample_curve``,
    ``pass_tables``, the passes and ``travel_times``) minus what they do not need."""
    _, ds, kappa, _ = arc_and_curvature((_D1_BASIS @ cp).T, (_D2_BASIS @ cp).T, _GRID)
    tables = pass_tables(ds, kappa, limits)  # Eqs. (13, 14, 19)
    w, w_forward_end, _ = max_allowable_squares(tables, v0, vs)

    # Eq. (12) summed from P, as travel_times: an interval of some length with v = 0 at both
    # ends (a stop inside the path) takes for ever
    v = [math.sqrt(x) for x in w]
    time_s = 0.0
    for dsi, a, b in zip(ds.tolist(), v, v[1:], strict=False):
        vsum = b + a
        time_s += 2.0 * dsi / vsum if vsum != 0.0 else (math.inf if dsi > 0.0 else 0.0)
    return time_s, math.sqrt(w_forward_end) - vs
