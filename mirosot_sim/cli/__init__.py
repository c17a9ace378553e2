"""The ``mirosot-sim`` command: ``run | watch | replay | serve | batch | compare | plan | validate |
bench``.

Each sub-command lives in its own module with ``register(subparsers)``; this module only wires
them and turns bad input into one line on stderr and exit status 2 (never a traceback); a stop
signal into exit status 128 + its number (130 SIGINT, 143 SIGTERM, 129 SIGHUP; see
:mod:`.signals`) and a stdout closed by its reader into a quiet exit 141.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from typing import NoReturn

from mirosot_sim.cli.signals import EXIT_CLOSED_STDOUT, received, silence_stdout, stop_signals
from mirosot_sim.errors import InputError

#: Sub-command modules, in the order ``--help`` lists them.
COMMANDS = ("run", "watch", "replay", "serve", "batch", "compare", "plan", "validate", "bench")

EXIT_OK = 0
EXIT_FAILED = 1  # an expectation or a regression check failed
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130  # 128 + SIGINT


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line and exit status 2."""

    def error(self, message: str) -> NoReturn:
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT)


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="mirosot-sim",
        description="MiroSot robot soccer simulator (small league 3 vs 3, middle league 5 vs 5).",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    sub.required = True
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"mirosot_sim.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"mirosot_sim.cli.{name}":
                raise
            continue  # a sub-command not built yet
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with stop_signals():
            status = int(args.func(args))
            sys.stdout.flush()  # a closed pipe shows here, not at the interpreter's exit
            return status
    except InputError as exc:
        print(f"mirosot-sim: error: {exc.one_line()}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt as exc:  # Interrupted (a stop signal) is one too
        stop = received(exc)
        print(f"mirosot-sim: interrupted ({stop.name})", file=sys.stderr)
        for note in getattr(exc, "__notes__", ()):
            print(f"mirosot-sim: {note}", file=sys.stderr)
        return stop.exit_status
    except BrokenPipeError:
        silence_stdout()
        return EXIT_CLOSED_STDOUT
    except OSError as exc:  # e.g. a disk that filled up while writing an output
        where = exc.filename or "<output>"
        print(f"mirosot-sim: error: {where}: cannot write: {exc.strerror}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
