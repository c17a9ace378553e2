"""The strike: how a robot with no kicker hits the ball where it is aimed, at the speed asked.

Below ``strategy`` and ``match``, which both use it (it imports neither; a test checks it):

- :mod:`~mirosot_sim.strike.model`: the collision model (the body's heading and speed at
  contact for the ball's direction and speed wanted, a resting or a rolling ball) and the
  ball's rolling;
- :mod:`~mirosot_sim.strike.approach`: where the robot goes before it strikes (the orbit round
  the ball, the line-up pose, the contact pose, the planned approach's gate, the walls);
- :mod:`~mirosot_sim.strike.meeting`: where and when the robot meets a moving ball;
- :mod:`~mirosot_sim.strike.travel`: the planner's travel time to a pose (the meeting's and the
  selection's);
- :mod:`~mirosot_sim.strike.phases`: the two state machines with their named phases
  (:class:`Strike`: orbit, line-up, strike, struck; :class:`RunIn`: plan, direct, run-in,
  past) and the run-in's command.

``strategy.actions.Striker`` (a team's hits and ``HitBall`` commands) and
``match.pilot.StrikeExecutor`` (the pilot's carrying out of ``PlanTo.strike``) are their thin
users. SI units; any frame, as long as one is used throughout.
"""

from mirosot_sim.strike.approach import Contact, Detour, facing_a_wall, hit_pose
from mirosot_sim.strike.model import (
    ball_speed_after_hit,
    ball_velocity_after_hit,
    contact_offset,
    hit_speed_for,
    predict_ball,
    strike_for,
)
from mirosot_sim.strike.phases import Phase, RunIn, Strike, run_in_command

__all__ = [
    "Contact",
    "Detour",
    "Phase",
    "RunIn",
    "Strike",
    "ball_speed_after_hit",
    "ball_velocity_after_hit",
    "contact_offset",
    "facing_a_wall",
    "hit_pose",
    "hit_speed_for",
    "predict_ball",
    "run_in_command",
    "strike_for",
]
