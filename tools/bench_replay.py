"""Replay and live-window benchmark: ``python tools/bench_replay.py [--seconds S] [--window]``.

The same as ``mirosot-sim bench replay``; prints one JSON object (see mirosot_sim.bench.replay).
"""

import sys

from mirosot_sim.bench.replay import main

raise SystemExit(main(sys.argv[1:]))
