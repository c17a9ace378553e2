"""The regression oracle: check (or ``--write``) the digests of mirosot_sim/match/golden.py."""

import sys

from mirosot_sim.match.golden import main

raise SystemExit(main(sys.argv[1:]))
