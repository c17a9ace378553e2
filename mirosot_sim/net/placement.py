"""Whether a team's own placement for a restart is legal (field frame, metres, radians).

During a restart's transition time a remote team may send where its robots should stand
(``VSSRef_Placement``). :func:`placement_problems` says what is wrong with it, given the
referee's own formation for that restart (which stays for the other team, for the ball and for
every robot the team leaves out). Empty: the placement is used. The laws checked:

- every robot named is one of the team's robots, once;
- the whole placement (the team's poses with everybody else's formation poses) passes
  :func:`mirosot_sim.match.formations.placement_problems`: footprints wholly inside the field,
  no overlaps with each other or with the ball;
- no offence at once: at most one of the team's robots in its own goal area and at most one in
  the opponent's (more would be a penalty or a goal kick at the first tick after the grace);
- kick-off: each robot wholly in the team's own half; the team not kicking off wholly outside
  the centre circle, the kicking team with at most one robot reaching into it;
- goal kick: the team not taking it wholly in its own half;
- penalty kick: at most one robot of the team reaching into the defending team's half (the
  kicker, or the defending goalkeeper);
- free ball: at most one robot of the team in the ball's quarter, none nearer the ball than
  ``rules.free_ball_distance_m`` less a centimetre.

With ``rules.placement_laws: vssreferee`` only the first two are checked: VSSReferee hands a
team's placement to the simulator as it is (its own formations, which put robots in the
opponent's half at a goal kick and at the centre circle's edge at a kick-off, are legal then by
construction).

"Wholly" and "reaching into" use the footprint's extent along the axis, (size/2)(|cos| + |sin|);
for the centre circle a robot is outside when its centre is at least the radius plus half its
diagonal from the centre spot.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from mirosot_sim.match.formations import Placement, RobotPose, own_side
from mirosot_sim.match.formations import placement_problems as formation_problems
from mirosot_sim.match.referee import Referee
from mirosot_sim.teams import team_of

FREE_BALL_TOLERANCE_M = 0.01
VSSREFEREE = "vssreferee"
"""``rules.placement_laws`` of the league's referee program: the physical checks alone."""


def _extent(theta: float, size: float) -> float:
    """Half the footprint's extent along x (or y) at heading ``theta``."""
    return 0.5 * size * (abs(math.cos(theta)) + abs(math.sin(theta)))


def placement_problems(
    referee: Referee,
    kind: str,
    restart_team: str | None,
    team: str,
    formation: Placement,
    robots: Mapping[str, RobotPose],
) -> list[str]:
    """What is wrong with ``team``'s placement ``robots`` for the restart ``kind`` (an event
    kind) taken by ``restart_team``, the referee's ``formation`` standing for the rest."""
    own = set(referee.formations.team_ids(team))
    problems = [f"{rid} is not a robot of {team}" for rid in robots if rid not in own]
    if problems:
        return problems
    combined = Placement({**formation.robots, **robots}, formation.ball)
    size = referee.robot_size
    problems = formation_problems(referee.field, size, referee.ball_radius, combined)
    if referee.rules.placement_laws == VSSREFEREE:
        return problems  # VSSReferee places what a team sends: only where bodies can stand
    side = own_side(team, referee.home_side)
    poses = {rid: combined.robots[rid] for rid in sorted(own) if rid in combined.robots}
    areas = [referee.robot_area(*pose) for pose in poses.values()]
    if areas.count(side) > 1:
        problems.append(f"more than one robot of {team} in its own goal area")
    if areas.count(-side) > 1:
        problems.append(f"more than one robot of {team} in the opponent's goal area")
    problems += _restart_problems(referee, kind, restart_team, team, side, formation, poses)
    return problems


def _restart_problems(
    referee: Referee,
    kind: str,
    restart_team: str | None,
    team: str,
    side: int,
    formation: Placement,
    poses: Mapping[str, RobotPose],
) -> list[str]:
    size = referee.robot_size
    # how far each robot reaches towards the other half (> 0: into it), and beyond its own
    reach = {rid: -side * x + _extent(th, size) for rid, (x, _, th) in poses.items()}
    if kind == "kickoff":
        return _kickoff_problems(referee, team == restart_team, team, poses, reach)
    if kind == "goal_kick" and team != restart_team:
        return [f"{rid} is not wholly in {team}'s own half" for rid, r in reach.items() if r > 0]
    if kind == "penalty":
        defending_side = side if team != restart_team else -side
        into = [
            rid for rid, (x, _, th) in poses.items() if defending_side * x + _extent(th, size) > 0.0
        ]
        if len(into) > 1:
            return [f"{', '.join(into)} reach into the defending half (one may)"]
    if kind == "free_ball":
        distance = referee.rules.free_ball_distance_m
        return _free_ball_problems(team, formation.ball, poses, distance)
    return []


def _kickoff_problems(
    referee: Referee,
    kicking: bool,
    team: str,
    poses: Mapping[str, RobotPose],
    reach: Mapping[str, float],
) -> list[str]:
    problems = [f"{rid} is not wholly in {team}'s own half" for rid, r in reach.items() if r > 0]
    clear = referee.field.config.centre_circle_radius_m + referee.robot_size / math.sqrt(2.0)
    inside = [rid for rid, (x, y, _) in poses.items() if math.hypot(x, y) < clear]
    if not kicking and inside:
        problems.append(f"{', '.join(inside)} not outside the centre circle")
    if kicking and len(inside) > 1:
        problems.append(f"{', '.join(inside)} in the centre circle (one may)")
    return problems


def _free_ball_problems(
    team: str, ball: tuple[float, float], poses: Mapping[str, RobotPose], distance: float
) -> list[str]:
    bx, by = ball
    in_quarter = [rid for rid, (x, y, _) in poses.items() if x * bx > 0.0 and y * by > 0.0]
    problems = []
    if len(in_quarter) > 1:
        problems.append(f"{', '.join(in_quarter)} in the ball's quarter (one may)")
    near = distance - FREE_BALL_TOLERANCE_M
    for rid, (x, y, _) in poses.items():
        if math.hypot(x - bx, y - by) < near:
            problems.append(f"{rid} nearer the ball than {near:.2f} m")
    assert all(team_of(rid) == team for rid in poses)
    return problems
