# mirosot-sim default configuration: every physical and control setting of a MiroSot small-league
# (3 vs 3) match; `league: middle` puts the middle league's preset (data/leagues/middle.yaml) in
# place of the values it sets. SI units, the unit in the key (`_m`, `_kg`, `_s`, `_hz`, `_mps`, `_mps2`, `_nm`,
# `_rad_s`); angles are given in degrees at this edge (`_deg`) and become radians inside.
# A scenario or a --config file overrides any of these key by key. Every key, its unit and what it
# does: docs/configuration.md.

league: small                       # small (3 a side, 1.50 x 1.30) | middle (5 a side, 2.20 x 1.80): docs/leagues.md
robots_per_team: 3                  # 1..11; ids home1..homeN, away1..awayN

field:                              # docs/field-and-rules.md
  length_m: 1.50                    # playing area along x (goal line to goal line)
  width_m: 1.30                     # playing area along y
  wall_thickness_m: 0.025
  wall_height_m: 0.05
  corner_leg_m: 0.07                # isosceles corner triangles (simulators in the wild: 0.082 or 0.05)
  goal_width_m: 0.40
  goal_depth_m: 0.10                # goal pocket behind each goal line
  goal_area_depth_m: 0.15           # goal area: depth along x in front of each goal
  goal_area_width_m: 0.70           # ... and width along y
  centre_circle_radius_m: 0.20
  penalty_mark_x_m: 0.375           # distance from the centre along the long axis (one simulator: 0.35)
  free_ball_mark_x_m: 0.375         # free-ball marks at (+-x, +-y)
  free_ball_mark_y_m: 0.25
  penalty_area_depth_m: 0.0         # penalty area in front of each goal: depth along x (0: none) ...
  penalty_area_width_m: 0.0         # ... and width along y

robot:
  size_m: 0.075                     # cube side
  mass_kg: 0.600
  wheel_track_m: 0.066              # distance between the two driving wheels' contact points
  wheel_radius_m: 0.020
  ground_friction: 0.456            # wheel-ground mu; mu*g = sqrt(2^2 + 4^2) m/s^2 (paper Eq. 18)
  body_friction: 0.30               # robot body against walls, robots and ball
  body_restitution: 0.40
  max_wheel_speed_mps: 2.5          # command limit of the wheel speed loop (wheel surface speed)
  rolling_resistance: 0.015         # rolling resistance coefficient of the wheels (force = c * N); 0: none

motor:                              # per wheel, DC motor with gearbox, seen at the wheel
  stall_torque_nm: 0.060            # at the wheel: 3 N at a 2 cm wheel, more than traction (1.34 N)
  no_load_speed_rad_s: 150.0        # at the wheel: 3 m/s surface speed at a 2 cm wheel
  wheel_inertia_kgm2: 2.0e-5        # rotor and gearbox reflected to the wheel axle
  speed_loop_gain: 10.0             # proportional gain of the wheel speed loop, command per (m/s) of error
  drivetrain_friction_nm: 0.002     # Coulomb friction torque of gearbox and bearings at the wheel axle; 0: none

ball:                               # orange golf ball
  diameter_m: 0.0427
  mass_kg: 0.046
  wall_restitution: 0.60
  robot_restitution: 0.50
  surface_friction: 0.20            # ball against walls and robot bodies
  sliding_friction: 0.20            # ball-ground mu while it slides after a hit
  rolling_friction: 0.035           # rolling resistance coefficient (deceleration = c * g)
  rest_speed_mps: 0.005             # below this the ball is put to rest

physics:
  gravity_mps2: 9.81
  camera_rate_hz: 60                # one decision/vision tick
  control_rate_hz: 60               # tracking controller: a multiple of camera rate, divides physics rate
  physics_rate_hz: 240              # pymunk step; wheel speed loops run at this rate
  solver_iterations: 10

vision:
  enabled: true                     # false: strategies see the truth, without noise or latency
  position_noise_m: 0.001           # standard deviation of x and y
  heading_noise_deg: 1.0            # standard deviation of the heading
  latency_frames: 2                 # camera frames between exposure and delivery
  dropout_probability: 0.01         # chance that one object is not detected in one frame

control:
  tracking_gain_x: 5.0              # Kanayama gains: along-track (1/s)
  tracking_gain_y: 80.0             # cross-track (1/m^2); stiffer amplifies vision noise
  tracking_gain_theta: 8.0          # heading (1/s)

planner:                            # paper Sections 4-6 and its test problem: docs/planner.md
  vmax_mps: 1.5
  at_max_mps2: 2.0                  # tangential limit of the friction ellipse (Eq. 19)
  ar_max_mps2: 4.0                  # radial limit of the friction ellipse (Eq. 19)
  method: paper                     # paper | min-time | fast: how the pilots shape their plans
  samples: 256                      # points along u for the velocity profile (plans, figures)
  match_samples: 96                 # the same when pilots re-plan during a match (speed)
  safety_factor_m: 0.01             # delta of Eqs. (21a, 21b)
  avoid_obstacles: true             # Section 6: plans keep clear of other robots and the walls

rules:                              # FIRA laws (docs/field-and-rules.md)
  half_duration_s: 300.0
  halves: 2
  kickoff: true
  goals: true
  free_ball: true
  stalemate_s: 10.0                 # free ball / goal kick after this long without progress
  stalemate_radius_m: 0.05          # "the ball not moving out of a small region"
  goal_kick: true
  penalty_kick: true
  goalkeeper_rule: true
  free_ball_distance_m: 0.25        # free ball: each team's taker this far from the ball (IEEE VSS: 0.20)
  penalty_area_defenders: 0         # most robots of a team in its own penalty area with the ball in it (0: no such law)
  penalty_area_attackers: 0         # ... in the opponents' penalty area (beyond: goal kick)
  area_foul_delay_s: 0.0             # two defenders/attackers (and penalty-area laws): called after this long (0: at once)
  area_fouls_need_ball: false       # ... only while the ball is in that goal area too
  stalemate_speed_mps: 0.0          # > 0: a stalemate is the ball this slow for stalemate_s (0: the radius)
  stalemate_in_goal_area: goal_kick # goal_kick | penalty (a penalty unless both teams dispute the ball)
  placement_laws: mirosot           # mirosot | vssreferee: how serve judges a team's placement
  transition_s: 4.0                 # serve: simulated seconds for the teams' placements after a restart

strategy:                           # the teams' strategies (docs/strategy.md)
  decide_budget_s: 1.0              # wall time a decide call may take; over it: a failed match (timeout)
