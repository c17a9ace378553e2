"""Benchmark: a full default match headless, any league or team size (bench/match.py)."""

import sys

from mirosot_sim.bench.match import main

raise SystemExit(main(sys.argv[1:]))
