"""VSSReferee's own formations (3v3), as its replacer places a team that sent no placement:
robot number -> (x, y, heading in degrees), the unit the league's programs use for placements.

Written for the tests from VSSReferee's replacer (``getKickoffPlacement``,
``getGoalKickPlacement``, ``getPenaltyPlacement``, ``getFreeBallPlacement``): a 1.50 x 1.30 m
field, 0.075 m robots, the free-ball marks at (+-0.375, +-0.40), number 0 the goalkeeper.
``left``: the team defends the goal at -x.
"""

from __future__ import annotations

Formation = dict[int, tuple[float, float, float]]

HALF_LENGTH = 0.75
ROBOT = 0.075
CENTRE_RADIUS = 0.20
MARK_X = HALF_LENGTH - 0.375  # 0.375
MARK_Y = 0.65 - 0.25  # 0.40
QUADRANT_SIGNS = {1: (1, 1), 2: (-1, 1), 3: (-1, -1), 4: (1, -1)}


def _factor(left: bool) -> float:
    return -1.0 if left else 1.0


def kickoff(left: bool) -> Formation:
    f = _factor(left)
    return {
        0: (f * (HALF_LENGTH - ROBOT), 0.0, 0.0),
        1: (f * CENTRE_RADIUS, 0.0, 0.0),
        2: (f * CENTRE_RADIUS * 2.0, 0.0, 0.0),
    }


def goal_kick(left: bool, taking: bool, keeper_at_top: bool = True) -> Formation:
    f = _factor(left)
    if taking:
        keeper = (f * 0.675, 0.270, f * -45.0) if keeper_at_top else (f * 0.675, -0.270, f * 45.0)
        return {
            0: keeper,
            1: (f * (MARK_X + ROBOT), MARK_Y - ROBOT, 0.0),
            2: (f * (MARK_X - ROBOT), -MARK_Y - ROBOT, 0.0),
        }
    return {
        0: (f * (HALF_LENGTH - ROBOT), 0.0, 0.0),
        1: (-f * (MARK_X - 2.0 * ROBOT), MARK_Y - 4.0 * ROBOT, 0.0),
        2: (-f * (MARK_X - 3.0 * ROBOT), -MARK_Y + ROBOT, 0.0),
    }


def penalty(left: bool, taking: bool) -> Formation:
    f = _factor(left)
    if taking:
        return {
            0: (f * (HALF_LENGTH - ROBOT), 0.0, 0.0),
            1: (-f * (MARK_X - 2.0 * ROBOT), 0.0, 0.0),
            2: (f * 1.5 * ROBOT, MARK_Y, 0.0),
        }
    return {
        0: (f * (HALF_LENGTH - ROBOT / 2.0), 0.0, 0.0),
        1: (-f * 1.5 * ROBOT, -MARK_Y, 0.0),
        2: (-f * 1.5 * ROBOT, MARK_Y - 2.0 * ROBOT, 0.0),
    }


def free_ball(left: bool, quadrant: int) -> Formation:
    sx, sy = QUADRANT_SIGNS[quadrant]
    mx, my = sx * MARK_X, sy * MARK_Y
    f = _factor(left)
    if left:
        keeper_y = {2: ROBOT, 3: -ROBOT}.get(quadrant, 0.0)
        support = {1: (0.1, -0.2), 2: (-0.3, -0.1), 3: (-0.3, 0.1), 4: (0.1, 0.2)}[quadrant]
        striker_x = mx - 0.2
    else:
        keeper_y = {1: ROBOT, 4: -ROBOT}.get(quadrant, 0.0)
        support = {1: (0.3, -0.1), 2: (-0.1, -0.2), 3: (-0.1, 0.2), 4: (0.3, 0.1)}[quadrant]
        striker_x = mx + 0.2
    return {
        0: (f * (HALF_LENGTH - ROBOT), keeper_y, 0.0),
        1: (striker_x, my, 0.0),
        2: (*support, 0.0),
    }
