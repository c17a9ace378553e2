"""compare benchmark: ``python tools/bench_compare.py [--pairs 6] [--jobs 2] ...``.

The same as ``mirosot-sim bench compare``; prints one JSON object (see mirosot_sim.bench.compare).
The ``__main__`` guard is needed: the worker processes (spawn start method) import the main
script again.
"""

import sys

from mirosot_sim.bench.compare import main

if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
