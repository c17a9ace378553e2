# A full default-vs-default middle-league match: 5 a side on the 2.20 x 1.80 m field, two
# 5-minute halves, kick-off formations placed by the referee, every rule on (the penalty-area
# laws of the league too), vision with noise and latency. docs/leagues.md.
name: kickoff_5v5
description: Full 5v5 middle-league match, the built-in default team against itself.
league: middle
seed: 1
full_match: true
teams:
  home: {strategy: default, colour: red}
  away: {strategy: default, colour: blue}
expect:
  - name: robots keep apart
    min_clearance: {min_m: -0.005}  # footprints never overlap by more than contact slop
