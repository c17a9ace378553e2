"""``mirosot-sim replay FILE``: a recording (a replay page ``.html`` or its ``.json``) in the
live window, or with ``--video OUT.mp4`` / ``--frames DIR`` rendered to a video without
simulating again (the recorder's frames: the cards held, the restarts in words).

Exit status 0; 2 on a file that is no recording, and without a display when no video is asked
for (``no display: use --video or --replay``).
"""

from __future__ import annotations

import argparse
from typing import Any

from mirosot_sim.cli.argtypes import number


def register(sub: Any) -> None:
    from mirosot_sim.cli.watch import add_window_arguments

    p = sub.add_parser("replay", help="play a recorded match (run --replay) in a window or to MP4")
    p.add_argument("file", metavar="FILE", help="a replay page (.html) or a recording (.json)")
    p.add_argument("--video", metavar="FILE.mp4", help="render it to an MP4 instead of a window")
    p.add_argument("--frames", metavar="DIR", help="render it to numbered PNG frames")
    p.add_argument(
        "--fps",
        type=number("--fps", whole=True, lo=1),
        default=None,
        help="video frame rate (default 30)",
    )
    add_window_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from mirosot_sim.render.recording import load

    recording = load(args.file)
    if args.video or args.frames:
        return _to_video(args, recording)
    from mirosot_sim.cli.watch import play_in_window, window_options
    from mirosot_sim.render import backend
    from mirosot_sim.render.sources import RecordedSource
    from mirosot_sim.render.window import need_display

    options = window_options(args)
    need_display()
    backend.pygame("replay")
    title = f"mirosot-sim replay {recording.meta['scenario']}"
    play_in_window(RecordedSource(recording), options, args, title)
    return 0


def _to_video(args: argparse.Namespace, recording: Any) -> int:
    from mirosot_sim.cli.outputs import check_output_dir, check_output_file
    from mirosot_sim.render.playback import record
    from mirosot_sim.render.recorder import recorder_from_args

    if args.video:
        check_output_file(args.video, "--video")
    if args.frames:
        check_output_dir(args.frames, "--frames")
    recorder = recorder_from_args(args)
    record(recording, recorder)
    return 0
