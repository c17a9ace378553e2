# The built-in default team against `keeper_and_strikers` in the middle league (5 a side on the
# 2.20 x 1.80 m field, docs/leagues.md): a sparring partner and a regression match. 120 s,
# every rule on (the penalty-area laws too), vision with noise and latency.
name: vs_keeper_and_strikers_5v5
description: The default team (home) against the naive `keeper_and_strikers` team (away), 5 a side, 120 s.
league: middle
seed: 0
duration_s: 120.0
teams:
  home: {strategy: default, colour: red}
  away: {strategy: keeper_and_strikers, colour: blue}
expect:
  - name: robots keep apart
    min_clearance: {min_m: -0.005}
