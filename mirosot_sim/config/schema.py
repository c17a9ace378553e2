"""Typed, frozen settings of a match: one dataclass per section of ``configs/default.yaml``.

Every number is in SI units, with the unit in the name. Angles are radians inside: a field named
``*_rad`` is read from the YAML key ``*_deg`` and converted on load (the only place degrees exist).
Each field's ``metadata`` gives the range the loader enforces (``lo``/``hi``, inclusive unless
``lo_open``) so that a negative mass or a friction of 3 is an input error, not a strange match.
The same field helpers (with a ``default`` for optional keys) describe the schemas of scenario
files: their script commands and expectations.
"""

from __future__ import annotations

from dataclasses import MISSING, dataclass, field
from typing import Any

#: The planner's methods (the planner's ``method``, a script ``plan``'s ``method``).
PLANNER_METHODS = ("paper", "min-time", "fast")
#: What a stalemate in a goal area gives (``rules.stalemate_in_goal_area``): a goal kick (the
#: MiroSot laws), or a penalty kick unless both teams dispute the ball (VSSReferee).
STALEMATE_IN_GOAL_AREA = ("goal_kick", "penalty")
#: How a remote team's placement is judged (``rules.placement_laws``,
#: :mod:`mirosot_sim.net.placement`).
PLACEMENT_LAWS = ("mirosot", "vssreferee")

#: The leagues a config names (``league``): each a preset of field, team size and laws over the
#: default (``small``), in ``mirosot_sim/data/leagues/<name>.yaml``; docs/leagues.md.
LEAGUES = ("small", "middle")

#: The largest team ``robots_per_team`` accepts (the large league's 11 a side).
MAX_ROBOTS_PER_TEAM = 11


def bounded(
    lo: float | None = None,
    hi: float | None = None,
    *,
    lo_open: bool = False,
    choices: Any = None,
    default: Any = MISSING,
) -> Any:
    """A dataclass field whose value the loader checks against a range (or ``choices``; for a
    tuple, each of its items); without ``default`` the key is required."""
    meta = {"lo": lo, "hi": hi, "lo_open": lo_open, "choices": choices}
    return field(default=default, metadata=meta)


def positive(default: Any = MISSING) -> Any:
    return bounded(0.0, None, lo_open=True, default=default)


def non_negative(default: Any = MISSING) -> Any:
    return bounded(0.0, None, default=default)


def fraction(default: Any = MISSING) -> Any:
    return bounded(0.0, 1.0, default=default)


@dataclass(frozen=True, slots=True)
class FieldConfig:
    """A MiroSot field (metres): the small league's by default, the league preset's otherwise.
    A penalty area of depth 0 is none (the small league has none)."""

    length_m: float = positive()
    width_m: float = positive()
    wall_thickness_m: float = positive()
    wall_height_m: float = positive()
    corner_leg_m: float = non_negative()
    goal_width_m: float = positive()
    goal_depth_m: float = positive()
    goal_area_depth_m: float = positive()
    goal_area_width_m: float = positive()
    centre_circle_radius_m: float = positive()
    penalty_mark_x_m: float = non_negative()
    free_ball_mark_x_m: float = non_negative()
    free_ball_mark_y_m: float = non_negative()
    penalty_area_depth_m: float = non_negative(default=0.0)
    penalty_area_width_m: float = non_negative(default=0.0)


@dataclass(frozen=True, slots=True)
class RobotConfig:
    """A differential-drive MiroSot robot (metres, kilograms)."""

    size_m: float = bounded(0.01, 0.075)
    mass_kg: float = bounded(0.0, 2.0, lo_open=True)
    wheel_track_m: float = positive()
    wheel_radius_m: float = positive()
    ground_friction: float = bounded(0.0, 2.0, lo_open=True)
    body_friction: float = bounded(0.0, 2.0)
    body_restitution: float = fraction()
    max_wheel_speed_mps: float = positive()
    rolling_resistance: float = bounded(0.0, 1.0)


@dataclass(frozen=True, slots=True)
class MotorConfig:
    """Per-wheel DC motor seen at the wheel axle (N m, rad/s, kg m^2)."""

    stall_torque_nm: float = positive()
    no_load_speed_rad_s: float = positive()
    wheel_inertia_kgm2: float = positive()
    speed_loop_gain: float = positive()
    drivetrain_friction_nm: float = non_negative()


@dataclass(frozen=True, slots=True)
class BallConfig:
    """Golf ball (metres, kilograms)."""

    diameter_m: float = positive()
    mass_kg: float = positive()
    wall_restitution: float = fraction()
    robot_restitution: float = fraction()
    surface_friction: float = bounded(0.0, 2.0)
    sliding_friction: float = bounded(0.0, 2.0)
    rolling_friction: float = bounded(0.0, 1.0)
    rest_speed_mps: float = non_negative()


@dataclass(frozen=True, slots=True)
class PhysicsConfig:
    """Clocks (Hz) and the pymunk solver: physics and control rates are multiples of camera."""

    gravity_mps2: float = positive()
    camera_rate_hz: int = bounded(1, 1000)
    control_rate_hz: int = bounded(1, 10000)
    physics_rate_hz: int = bounded(1, 100000)
    solver_iterations: int = bounded(1, 1000)

    @property
    def substeps(self) -> int:
        """Physics steps per camera tick."""
        return self.physics_rate_hz // self.camera_rate_hz

    @property
    def physics_dt_s(self) -> float:
        return 1.0 / self.physics_rate_hz

    @property
    def camera_dt_s(self) -> float:
        return 1.0 / self.camera_rate_hz


@dataclass(frozen=True, slots=True)
class VisionConfig:
    """Camera measurement model (metres, radians, camera frames)."""

    enabled: bool = bounded()
    position_noise_m: float = non_negative()
    heading_noise_rad: float = non_negative()
    latency_frames: int = bounded(0, 60)
    dropout_probability: float = bounded(0.0, 1.0)


@dataclass(frozen=True, slots=True)
class ControlConfig:
    """Tracking controller gains (Kanayama et al.: 1/s, 1/m^2, 1/s)."""

    tracking_gain_x: float = non_negative()
    tracking_gain_y: float = non_negative()
    tracking_gain_theta: float = non_negative()


@dataclass(frozen=True, slots=True)
class PlannerConfig:
    """Bezier planner limits (paper Sections 4-5; m/s, m/s^2)."""

    vmax_mps: float = positive()
    at_max_mps2: float = positive()
    ar_max_mps2: float = positive()
    method: str = bounded(choices=PLANNER_METHODS)
    samples: int = bounded(16, 100000)
    match_samples: int = bounded(16, 100000)
    safety_factor_m: float = non_negative()
    avoid_obstacles: bool = bounded()


@dataclass(frozen=True, slots=True)
class RulesConfig:
    """FIRA laws the referee enforces, each switchable (seconds, metres)."""

    half_duration_s: float = positive()
    halves: int = bounded(1, 2)
    kickoff: bool = bounded()
    goals: bool = bounded()
    free_ball: bool = bounded()
    stalemate_s: float = positive()
    stalemate_radius_m: float = positive()
    goal_kick: bool = bounded()
    penalty_kick: bool = bounded()
    goalkeeper_rule: bool = bounded()
    free_ball_distance_m: float = positive(default=0.25)  # each team's taker from the ball
    #: most robots of a team in its own / the opponents' penalty area with the ball in it
    #: (a penalty kick / goal kick beyond; 0: no such law, as in the small league)
    penalty_area_defenders: int = bounded(0, MAX_ROBOTS_PER_TEAM, default=0)
    penalty_area_attackers: int = bounded(0, MAX_ROBOTS_PER_TEAM, default=0)
    # how the area fouls and the stalemate are timed, and how placements are judged: the
    # defaults are the MiroSot laws, configs/vssreferee.yaml the league referee program's
    area_foul_delay_s: float = non_negative(default=0.0)
    area_fouls_need_ball: bool = bounded(default=False)
    stalemate_speed_mps: float = non_negative(default=0.0)
    stalemate_in_goal_area: str = bounded(choices=STALEMATE_IN_GOAL_AREA, default="goal_kick")
    placement_laws: str = bounded(choices=PLACEMENT_LAWS, default="mirosot")
    transition_s: float = non_negative(default=4.0)


@dataclass(frozen=True, slots=True)
class StrategyConfig:
    """What a team's strategy may take (seconds of wall time; the only wall-clock setting: it
    ends a hung strategy, never changes what a match does)."""

    decide_budget_s: float = non_negative()  # per decide call; 0: no limit


@dataclass(frozen=True, slots=True)
class Config:
    """All settings of a match."""

    field: FieldConfig
    robot: RobotConfig
    motor: MotorConfig
    ball: BallConfig
    physics: PhysicsConfig
    vision: VisionConfig
    control: ControlConfig
    planner: PlannerConfig
    rules: RulesConfig
    strategy: StrategyConfig
    league: str = bounded(choices=LEAGUES, default="small")
    robots_per_team: int = bounded(1, MAX_ROBOTS_PER_TEAM, default=3)
