# The built-in default team against `keeper_and_strikers`, a naive team a new user writes in minutes
# (mirosot_sim/strategy/naive.py): a sparring partner and a regression match. 120 s, every
# rule on, vision with noise and latency.
name: vs_keeper_and_strikers
description: The default team (home) against the naive `keeper_and_strikers` team (away), 120 s.
seed: 0
duration_s: 120.0
teams:
  home: {strategy: default, colour: red}
  away: {strategy: keeper_and_strikers, colour: blue}
expect:
  - name: robots keep apart
    min_clearance: {min_m: -0.005}
