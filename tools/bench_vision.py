"""Vision batch benchmark: ``python tools/bench_vision.py [--sizes 1,8,64] [--ticks T] ...``.

The same as ``mirosot-sim bench vision``; prints one JSON object (see mirosot_sim.bench.vision).
"""

import sys

from mirosot_sim.bench.vision import main

raise SystemExit(main(sys.argv[1:]))
