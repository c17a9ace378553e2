"""Network tests: those that need protobuf (the ``net`` extra) are not collected without it."""

from __future__ import annotations

import importlib.util

NEED_PROTOBUF = [
    "test_net_messages.py",
    "test_net_codec.py",
    "test_net_frames.py",
    "test_net_serve.py",
    "test_net_cli.py",
    "test_net_bench.py",
    "test_net_hostile.py",
    "test_net_vssreferee.py",
    "test_net_middle.py",
]

collect_ignore = NEED_PROTOBUF if importlib.util.find_spec("google.protobuf") is None else []
