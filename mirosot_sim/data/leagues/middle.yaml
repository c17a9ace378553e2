# The middle league (MiroSot middle league, IEEE VSSS 5v5): 5 robots a side on a 2.20 x 1.80 m
# field, as the league's referee program lays it out (docs/leagues.md). `league: middle` puts
# these in place of configs/default.yaml's values; any key a file or a scenario sets still wins.
robots_per_team: 5

field:
  length_m: 2.20
  width_m: 1.80
  corner_leg_m: 0.0733              # 2.20 x 5/150
  goal_width_m: 0.40
  goal_depth_m: 0.15
  goal_area_depth_m: 0.15
  goal_area_width_m: 0.50
  penalty_area_depth_m: 0.35        # the "big" area in front of the goal area
  penalty_area_width_m: 0.80
  centre_circle_radius_m: 0.25
  penalty_mark_x_m: 0.725           # 0.375 from the goal line
  free_ball_mark_x_m: 0.55          # a quarter of the length
  free_ball_mark_y_m: 0.60          # a third of the width

rules:
  free_ball_distance_m: 0.30
  penalty_area_defenders: 4         # five defenders in the own penalty area with the ball: penalty kick
  penalty_area_attackers: 3         # four attackers in the opponents' with the ball: goal kick
