"""Instructions a match costs, counted by valgrind's callgrind: a figure that the machine's load
does not move (docs/design.md, "Showing a refactor left play unchanged").

    python tools/count_instructions.py [--scenario kickoff_3v3.yaml] [--seed 1] [--duration 5]

Prints one JSON object: the instructions of the whole process (Python's start and the imports
included), of the same process playing one camera tick (the set-up), their difference (the
match's other ticks) and that per camera tick. Needs ``valgrind`` on PATH.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
ONE_TICK_S = 1.0 / 60.0  # the default camera rate's tick
PLAY = (
    "import sys\n"
    "from mirosot_sim.match.loop import Match\n"
    "from mirosot_sim.match.scenario import load_scenario\n"
    "m = Match(load_scenario(sys.argv[1]), seed=int(sys.argv[2]), duration_s=float(sys.argv[3]))\n"
    "print(m.run().metrics['ticks'])\n"
)


def count(scenario: Path, seed: int, duration_s: float) -> tuple[int, int]:
    """(instructions, ticks) of one process playing ``scenario`` for ``duration_s``."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        run = subprocess.run(
            [
                "valgrind",
                "--tool=callgrind",
                f"--callgrind-out-file={out}",
                sys.executable,
                "-c",
                PLAY,
                str(scenario),
                str(seed),
                str(duration_s),
            ],
            capture_output=True,
            text=True,
            check=True,
            env={**os.environ, "PYTHONHASHSEED": "0"},  # the same dict layouts every run
        )
    found = re.search(r"Collected\s*:\s*(\d+)", run.stderr)
    if found is None:
        raise RuntimeError(f"no instruction count in valgrind's output:\n{run.stderr[-2000:]}")
    return int(found.group(1)), int(run.stdout.split()[-1])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="count_instructions", description=__doc__)
    parser.add_argument("--scenario", default="kickoff_3v3.yaml", help="a file under scenarios/")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--duration", type=float, default=5.0, help="simulated s")
    args = parser.parse_args(argv)
    if shutil.which("valgrind") is None:
        print("count_instructions: valgrind is not on PATH", file=sys.stderr)
        return 2
    scenario = Path(args.scenario)
    if not scenario.is_file():
        scenario = SCENARIOS / args.scenario
    total, ticks = count(scenario, args.seed, args.duration)
    # the set-up: the same process playing one camera tick (a match lasts more than 0 s)
    setup, setup_ticks = count(scenario, args.seed, ONE_TICK_S)
    print(
        json.dumps(
            {
                "benchmark": "instructions",
                "scenario": scenario.name,
                "seed": args.seed,
                "duration_s": args.duration,
                "ticks": ticks,
                "instructions": total,
                "setup_instructions": setup,
                "match_instructions": total - setup,
                "instructions_per_tick": round((total - setup) / max(ticks - setup_ticks, 1)),
            }
        )
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
