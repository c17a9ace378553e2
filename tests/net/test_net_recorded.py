"""Datagrams as a league team's software sends them, replayed on loopback against ``serve``
with the FIRASim robot and VSSReferee's rules: a placement in degrees on every frame while play
is stopped as far as it knows (it reads the referee a frame late, so its placement goes out
again after the transition ended), one command packet per robot, wheel speeds above the
robot's limit.

The datagrams are bytes (``data/vss_team_datagrams.jsonl``, serialised once from the protocol's
field tables): what is replayed is exactly what such software puts on the wire.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest
from harness import FIRASIM, play, scenario
from wire import FOUL_NAME, Client

from mirosot_sim.net.server import ServeOptions

HERE = Path(__file__).resolve().parent
VSSREFEREE = HERE.parents[1] / "configs" / "vssreferee.yaml"
RECORDED = [
    json.loads(line)
    for line in (HERE / "data" / "vss_team_datagrams.jsonl").read_text().splitlines()
]
PLACEMENTS = [bytes.fromhex(d["hex"]) for d in RECORDED if d["stream"] == "placement"]
COMMANDS = [bytes.fromhex(d["hex"]) for d in RECORDED if d["stream"] == "commands"]
TOP_MPS = 1.2  # configs/firasim-vss.yaml's robot.max_wheel_speed_mps


def _replay(per_robot: bool) -> Any:
    seen = {"fouls": 0}  # the referee commands read before this frame: the team reacts late

    def answer(client: Client, env: Any, k: int) -> None:
        known = client.fouls[: seen["fouls"]]
        seen["fouls"] = len(client.fouls)
        if known and FOUL_NAME[known[-1].foul] != "GAME_ON":  # stopped, as far as it knows
            for data in PLACEMENTS:
                client.send_raw(data, placement=True)
        if per_robot:
            for data in COMMANDS:
                client.send_raw(data)
        else:  # the same commands in one packet
            client.send_raw(b"".join(COMMANDS))  # repeated fields concatenate on the wire

    options = ServeOptions(remote=("home",), lockstep=True)
    return play(scenario(FIRASIM, VSSREFEREE), options, answer, duration_s=1.0)


def test_a_recorded_team_session_plays_cleanly(capsys: pytest.CaptureFixture[str]) -> None:
    played = _replay(per_robot=True)
    network = played.outcome.network
    assert network["rounds"] == 60  # one packet per robot: each tick waited for all three
    assert [f.step for f in played.frames] == list(range(61))
    # the placement in degrees: used, the keeper facing +y (90 degrees, not 90 rad)
    (placement,) = [e for e in played.outcome.result.events if e["kind"] == "placement"]
    assert (placement["source"], placement["reason"]) == ("team", "legal")
    placed = next(
        f
        for f in played.frames
        if any(
            r.robot_id == 1 and r.x == pytest.approx(-0.2, abs=1e-3) for r in f.frame.robots_blue
        )
    )
    keeper = next(r for r in placed.frame.robots_blue if r.robot_id == 0)
    assert keeper.orientation == pytest.approx(math.pi / 2, abs=0.02)
    # a placement on every stopped frame: the first is taken, the rest counted, no warning
    assert network["placements_repeated"] > 0
    assert network["ignored_total"] == 0
    assert "ignored" not in capsys.readouterr().err
    # wheel speeds above the limit: clipped (two robots of three, every frame answered)
    answered = len(played.frames)
    assert 2 * (answered - 1) <= network["commands_clipped"] <= 2 * answered
    speeds = [math.hypot(r.vx, r.vy) for f in played.frames for r in f.frame.robots_blue]
    assert max(speeds) <= TOP_MPS * 1.02
    assert max(speeds) > 0.9 * TOP_MPS  # the clipped command still drives at the top speed
    assert played.outcome.result.error is None


def test_one_packet_per_robot_is_the_same_match_as_one_packet() -> None:
    assert (
        _replay(per_robot=True).outcome.result.digest
        == _replay(per_robot=False).outcome.result.digest
    )
