"""VSSReferee's own 5v5 formations, as its replacer places a team that sent no placement:
robot number -> (x, y, heading in degrees), the unit the league's programs use for placements.

Written for the tests from VSSReferee's replacer (``getPlacementFrameByFoul``) and its table of
placements (``replacements.json``, category ``5v5``), on its 2.20 x 1.80 m field:

- the table gives each role's spot for the team defending the goal at +x, one for the team
  taking the restart (``foul_kicker``) and one for the other (``foul_receiver``); a team
  defending -x (``left``) has every x negated (headings 0 stay 0);
- number 0 is the goalkeeper; numbers 1..4 take the other roles in the order the replacer walks
  them (its map's keys, alphabetical): attacker, defender, midfielder, supporter;
- free ball: the team whose attacking half holds the ball takes it; number 1 stands on the
  free-ball mark's line 0.25 m nearer its own goal, numbers 2..4 are defender, midfielder,
  supporter, with y negated when the ball is in quadrant 3 or 4;
- goal kick: the taking keeper stands at the top or the bottom of its area (the replacer draws
  which at random) facing along the line from the ball (at (+-0.95, +-0.25), on the keeper's
  side) to itself, in [0, 360) degrees.
"""

from __future__ import annotations

import math

Formation = dict[int, tuple[float, float, float]]
Spots = dict[str, tuple[tuple[float, float], tuple[float, float]]]  # role: (kicker, receiver)

ROLES = ("attacker", "defender", "midfielder", "supporter")
KICKOFF: Spots = {
    "goalkeeper": ((1.1, 0.0), (1.1, 0.0)),
    "attacker": ((0.3, 0.0), (0.3, 0.0)),
    "supporter": ((0.45, 0.2), (0.45, 0.2)),
    "midfielder": ((0.45, -0.2), (0.45, -0.2)),
    "defender": ((0.7, 0.0), (0.7, 0.0)),
}
GOAL_KICK: Spots = {
    "goalkeeper": ((1.03, 0.2), (1.03, 0.0)),
    "attacker": ((-0.45, 0.45), (0.15, 0.0)),
    "supporter": ((-0.4, 0.2), (0.2, 0.4)),
    "midfielder": ((-0.2, -0.4), (0.5, -0.3)),
    "defender": ((0.4, -0.5), (0.6, -0.6)),
}
PENALTY: Spots = {
    "goalkeeper": ((1.03, 0.0), (1.0625, 0.0)),
    "attacker": ((-0.6, 0.0), (-0.3, -0.7)),
    "supporter": ((0.3, -0.45), (-0.3, -0.2)),
    "midfielder": ((0.3, 0.05), (-0.3, 0.3)),
    "defender": ((0.3, 0.55), (-0.3, 0.8)),
}
FREE_BALL: Spots = {
    "goalkeeper": ((1.03, 0.0), (1.03, 0.0)),
    "supporter": ((-0.7, -0.1), (0.4, -0.1)),
    "midfielder": ((0.4, -0.6), (-0.4, 0.0)),
    "defender": ((0.4, 0.6), (0.3, -0.5)),
}
MARK = (0.55, 0.60)  # its free-ball marks: a quarter of the length, a third of the width
FREE_BALL_TAKER_M = 0.25
GOAL_KICK_BALL = (0.95, 0.25)
QUADRANT_SIGNS = {1: (1, 1), 2: (-1, 1), 3: (-1, -1), 4: (1, -1)}


def _place(spots: Spots, roles: tuple[str, ...], left: bool, taking: bool) -> Formation:
    f = -1.0 if left else 1.0
    k = 0 if taking else 1
    out: Formation = {}
    for number, role in enumerate(roles):
        x, y = spots[role][k]
        out[number] = (f * x, y, 0.0)
    return out


def kickoff(left: bool, taking: bool) -> Formation:
    return _place(KICKOFF, ("goalkeeper", *ROLES), left, taking)


def penalty(left: bool, taking: bool) -> Formation:
    return _place(PENALTY, ("goalkeeper", *ROLES), left, taking)


def goal_kick(left: bool, taking: bool, keeper_at_top: bool = True) -> Formation:
    out = _place(GOAL_KICK, ("goalkeeper", *ROLES), left, taking)
    if taking:
        gx, gy, _ = out[0]
        gy = gy if keeper_at_top else -gy
        bx = math.copysign(GOAL_KICK_BALL[0], gx)
        by = GOAL_KICK_BALL[1] if keeper_at_top else -GOAL_KICK_BALL[1]
        heading = math.degrees(math.atan2(gy - by, gx - bx)) % 360.0
        out[0] = (gx, gy, heading)
    return out


def free_ball_taker(left: bool, quadrant: int) -> bool:
    """Whether the team takes the free ball: the ball is in its attacking half."""
    return (QUADRANT_SIGNS[quadrant][0] > 0) == left


def free_ball(left: bool, quadrant: int) -> Formation:
    taking = free_ball_taker(left, quadrant)
    out = _place(FREE_BALL, ("goalkeeper",), left, taking)
    sx, sy = QUADRANT_SIGNS[quadrant]
    mx, my = sx * MARK[0], sy * MARK[1]
    out[1] = (mx - FREE_BALL_TAKER_M if left else mx + FREE_BALL_TAKER_M, my, 0.0)
    f = -1.0 if left else 1.0
    for number, role in enumerate(("defender", "midfielder", "supporter"), start=2):
        x, y = FREE_BALL[role][0 if taking else 1]
        out[number] = (f * x, -y if quadrant in (3, 4) else y, 0.0)
    return out
