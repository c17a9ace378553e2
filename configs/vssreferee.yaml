# The rules as the league's referee program, VSSReferee, judges them (3v3, and 5v5 with
# `league: middle`), for `mirosot-sim run` and `mirosot-sim serve` (--config
# configs/vssreferee.yaml; with a FIRASim-like robot add --config configs/firasim-vss.yaml).
# Everything not set here stays the MiroSot laws of configs/default.yaml (or the middle league's
# preset). What VSSReferee does and what still differs: docs/network.md.

rules:
  half_duration_s: 300.0            # its halfTime
  # two defenders (penalty kick) and two attackers (goal kick): more than one robot of a team and
  # the ball in a goal area together for 2 s without a break (its checkers' timers); in the
  # middle league the same timer holds for five defenders and four attackers in a penalty area
  area_foul_delay_s: 2.0
  area_fouls_need_ball: true
  # stuck ball: slower than ballMinSpeedForStuck for stuckedBallTime; in a goal area a penalty
  # kick for the attackers unless a robot of each team is within 1.5 robot lengths (goal kick)
  stalemate_s: 10.0
  stalemate_speed_mps: 0.1
  stalemate_in_goal_area: penalty
  goalkeeper_rule: false            # VSSReferee has no rule on a keeper keeping the ball
  placement_laws: vssreferee        # a team's placement stands wherever bodies fit
  transition_s: 3.0                 # its transitionTime
