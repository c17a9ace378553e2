"""``serve`` end to end over loopback sockets: a client written from the protocol tables drives
remote teams (every datagram to 127.0.0.1; short matches)."""

from __future__ import annotations

import math
import threading
from pathlib import Path
from typing import Any

import pytest
from harness import FIRASIM, play, scenario
from wire import BLUE, FOUL, FOUL_NAME, YELLOW, Client

from mirosot_sim.net.colours import Colours
from mirosot_sim.net.server import ServeOptions

ALL_STOP = {0: (0.0, 0.0), 1: (0.0, 0.0), 2: (0.0, 0.0)}


def blue_robot(env: Any, number: int) -> Any:
    return next(r for r in env.frame.robots_blue if r.robot_id == number)


def test_lockstep_frames_every_tick_and_wheels_move_robots_by_the_wheel_radius() -> None:
    omega = 20.0  # rad/s on both wheels of blue 0 (home1, the keeper, facing +x)

    def answer(client: Client, env: Any, k: int) -> None:
        client.send_wheels(False, {0: (omega, omega), 1: (0.0, 0.0), 2: (0.0, 0.0)})

    options = ServeOptions(remote=("home",), lockstep=True, transition_s=0.0)
    played = play(scenario(FIRASIM), options, answer, duration_s=1.0)
    frames = played.frames
    assert len(frames) == 61  # the first frame, then one per camera tick of 1 s at 60 Hz
    assert [f.step for f in frames] == list(range(61))
    assert all(len(f.frame.robots_blue) == 3 and len(f.frame.robots_yellow) == 3 for f in frames)
    assert all(f.field.length == pytest.approx(1.5) for f in frames)
    # FIRASim's wheel: 0.026 m, so 20 rad/s is 0.52 m/s once the wheel loops have settled
    a, b = blue_robot(frames[30], 0), blue_robot(frames[60], 0)
    speed = math.hypot(b.x - a.x, b.y - a.y) / 0.5
    assert speed == pytest.approx(omega * 0.026, rel=0.03)
    assert math.hypot(b.vx, b.vy) == pytest.approx(0.52, rel=0.03)
    assert played.outcome.result.sim_time_s == pytest.approx(1.0)
    network = played.outcome.network
    assert network["rounds"] == 60
    spent = network["time_s"]  # the wall time of serving, split three ways
    assert spent["tick"] > 0.0 and spent["waiting"] > 0.0 and spent["network"] >= 0.0
    assert sum(spent.values()) == pytest.approx(network["wall_time_s"], abs=1e-3)
    cpu = network["cpu_s"]  # processor time: never more than the wall time it was used in
    assert 0.0 < cpu["tick"] <= spent["tick"] + 0.01 and cpu["network"] >= 0.0
    assert cpu["tick"] + cpu["network"] <= network["wall_time_s"] + 0.01


def test_referee_kickoff_then_game_on_and_a_legal_placement_is_applied() -> None:
    legal = {0: (-0.60, 0.10, 0.0), 1: (-0.069, 0.0, 0.0), 2: (-0.30, -0.30, 0.0)}
    sent: list[int] = []

    def answer(client: Client, env: Any, k: int) -> None:
        if client.fouls and not sent:
            client.send_placement(BLUE, legal)
            sent.append(k)
        client.send_wheels(False, ALL_STOP)

    options = ServeOptions(remote=("home",), lockstep=True)
    played = play(scenario(), options, answer, duration_s=0.5)
    names = [FOUL_NAME[f.foul] for f in played.fouls]
    assert names[:2] == ["KICKOFF", "GAME_ON"]
    assert names[-1] == "HALT"
    kickoff = played.fouls[0]
    assert kickoff.teamcolor == BLUE and kickoff.gameHalf == 1  # home kicks off, home is blue
    last = played.frames[-1]
    assert (blue_robot(last, 2).x, blue_robot(last, 2).y) == pytest.approx((-0.30, -0.30), abs=1e-3)
    assert (blue_robot(last, 0).x, blue_robot(last, 0).y) == pytest.approx((-0.60, 0.10), abs=1e-3)
    events = [e for e in played.outcome.result.events if e["kind"] == "placement"]
    assert events == [
        {
            "t": events[0]["t"],
            "kind": "placement",
            "team": "home",
            "source": "team",
            "reason": "legal",
            "restart": "kickoff",
        }
    ]
    assert events[0]["t"] < 0.1  # ended early: the only remote team placed


def test_an_illegal_placement_keeps_the_referee_formation() -> None:
    illegal = {2: (0.30, 0.30, 0.0)}  # in the opponent's half at a kick-off

    def answer(client: Client, env: Any, k: int) -> None:
        if k == 1:
            client.send_placement(BLUE, illegal)
        client.send_wheels(False, ALL_STOP)

    options = ServeOptions(remote=("home",), lockstep=True)
    played = play(scenario(), options, answer, duration_s=0.3)
    first, last = played.frames[0], played.frames[-1]
    assert blue_robot(last, 2).x == pytest.approx(blue_robot(first, 2).x, abs=1e-3)
    assert blue_robot(last, 2).x < 0.0
    (event,) = [e for e in played.outcome.result.events if e["kind"] == "placement"]
    assert event["source"] == "referee"
    assert (
        "home2" not in event["reason"]
        and "home3 is not wholly in home's own half" in (event["reason"])
    )


def test_no_placement_gets_the_formation_after_the_transition_time() -> None:
    options = ServeOptions(remote=("home",), lockstep=True, transition_s=0.25)
    played = play(
        scenario(), options, lambda c, e, k: c.send_wheels(False, ALL_STOP), duration_s=0.5
    )
    names = [FOUL_NAME[f.foul] for f in played.fouls]
    assert names == ["KICKOFF", "GAME_ON", "HALT"]
    (event,) = [e for e in played.outcome.result.events if e["kind"] == "placement"]
    assert event["reason"] == "no placement from the team"
    assert event["t"] == pytest.approx(0.25)  # 15 held ticks, then the 16th round ends it


def test_a_replacement_places_the_ball_where_the_referee_runs_no_restarts(tmp_path: Path) -> None:
    drill = tmp_path / "drill.yaml"
    drill.write_text(
        "rules: {kickoff: false, free_ball: false, goal_kick: false, penalty_kick: false}\n"
    )

    def answer(client: Client, env: Any, k: int) -> None:
        if k == 3:
            client.send_ball(-0.10, 0.40)  # clear of every robot
        client.send_wheels(False, ALL_STOP)

    options = ServeOptions(remote=("home",), lockstep=True)
    played = play(scenario(drill), options, answer, duration_s=0.2)
    ball = played.frames[5].frame.ball
    assert (ball.x, ball.y) == pytest.approx((-0.10, 0.40), abs=1e-6)
    kinds = [e["kind"] for e in played.outcome.result.events]
    assert kinds == ["replacement"]
    assert [FOUL_NAME[f.foul] for f in played.fouls] == ["GAME_ON", "HALT"]


def test_a_replacement_in_a_refereed_match_is_refused_and_counted() -> None:
    def answer(client: Client, env: Any, k: int) -> None:
        if k == 2:
            client.send_ball(0.30, -0.20)
        client.send_wheels(False, ALL_STOP)

    options = ServeOptions(remote=("home",), lockstep=True)
    played = play(scenario(), options, answer, duration_s=0.1)
    ball = played.frames[-1].frame.ball
    assert (ball.x, ball.y) == pytest.approx((0.0, 0.0), abs=1e-6)
    assert played.outcome.network["ignored"]["replace_refused"] == 1


def test_garbage_is_survived_and_counted() -> None:
    def answer(client: Client, env: Any, k: int) -> None:
        if k == 2:
            client.send_raw(b"\xff\xff\xff\xff")  # not protobuf
            client.send_raw(b"\x0a" + b"\x00" * 2000)  # oversized
            client.send_raw(b"\xff\xff", placement=True)
            client.send_wheels(False, {0: (math.nan, 1.0)})
            client.send_wheels(False, {1: (math.inf, 1.0)})
            client.send_wheels(False, {7: (1.0, 1.0)})  # no blue robot 7
            client.send_wheels(True, {0: (1.0, 1.0)})  # yellow is the scenario's team
        client.send_wheels(False, ALL_STOP)

    options = ServeOptions(remote=("home",), lockstep=True, transition_s=0.0)
    played = play(scenario(), options, answer, duration_s=0.2)
    ignored = played.outcome.network["ignored"]
    assert ignored["malformed"] == 2
    assert ignored["oversized"] == 1
    assert ignored["non_finite"] == 2
    assert ignored["unknown_robot"] == 1
    assert ignored["other_colour"] == 1
    assert played.outcome.network["ignored_total"] == 7
    assert len(played.frames) == 13  # every tick was played


def _scripted_run(seed: int, omega: float) -> str:
    def answer(client: Client, env: Any, k: int) -> None:
        turn = 3.0 * math.sin(0.1 * k)
        client.send_wheels(False, {0: (omega + turn, omega - turn), 1: (omega, omega)})

    options = ServeOptions(remote=("home",), lockstep=True, transition_s=0.1)
    played = play(scenario(), options, answer, duration_s=0.75, seed=seed)
    return str(played.outcome.result.digest)


def test_two_lockstep_runs_with_one_command_sequence_give_one_digest() -> None:
    first = _scripted_run(3, 15.0)
    assert _scripted_run(3, 15.0) == first
    assert _scripted_run(3, 5.0) != first  # the commands do move the match


def test_both_teams_remote() -> None:
    def answer(client: Client, env: Any, k: int) -> None:
        if k == 1:
            client.send_placement(YELLOW, {2: (-0.30, -0.30, 0.0)})  # home, defending -x
            client.send_placement(BLUE, {2: (0.30, 0.30, 180.0)})
        client.send_wheels(False, {0: (10.0, 10.0)})
        client.send_wheels(True, {0: (10.0, 10.0)})

    options = ServeOptions(remote=("home", "away"), lockstep=True, colours=Colours("yellow"))
    played = play(scenario(), options, answer, duration_s=0.4)
    placements = [e for e in played.outcome.result.events if e["kind"] == "placement"]
    assert [(e["team"], e["source"]) for e in placements] == [("home", "team"), ("away", "team")]
    kickoff = played.fouls[0]
    assert kickoff.foul == FOUL["KICKOFF"] and kickoff.teamcolor == YELLOW  # home is yellow now
    last = played.frames[-1]
    yellow_2 = next(r for r in last.frame.robots_yellow if r.robot_id == 2)
    assert (yellow_2.x, yellow_2.y) == pytest.approx((-0.30, -0.30), abs=1e-3)
    blue_0_first = blue_robot(played.frames[0], 0)
    assert blue_robot(last, 0).x < blue_0_first.x - 0.02  # away's keeper drove towards -x


def test_a_silent_remote_team_ends_the_run_naming_it() -> None:
    options = ServeOptions(remote=("home",), lockstep=True, give_up_s=0.3)
    played = play(scenario(), options, lambda c, e, k: None, duration_s=1.0)
    assert played.outcome.gave_up is not None
    assert "blue (home) silent for 0.3 s" in played.outcome.gave_up
    assert played.outcome.result.sim_time_s == 0.0
    # the frame went out at 60 Hz meanwhile: 18 in 0.3 s, at least 5 even on a saturated machine
    assert played.outcome.network["frames_resent"] >= 5


def test_idle_stepping_plays_on_without_commands() -> None:
    options = ServeOptions(remote=("home",), lockstep=True, idle_step_s=0.005)
    played = play(scenario(), options, lambda c, e, k: None, duration_s=0.2)
    assert played.outcome.gave_up is None
    assert played.outcome.result.metrics["ticks"] == 12


def test_real_time_pacing_holds_the_last_command() -> None:
    def answer(client: Client, env: Any, k: int) -> None:
        if k == 1:
            client.send_wheels(False, {0: (20.0, 20.0)})

    options = ServeOptions(remote=("home",), speed=4.0, transition_s=0.0)
    played = play(scenario(FIRASIM), options, answer, duration_s=1.0)
    assert played.outcome.result.metrics["ticks"] == 60
    assert math.hypot(blue_robot(played.frames[-1], 0).vx, 0.0) == pytest.approx(0.52, rel=0.05)
    publication = played.outcome.network["publication"]
    assert publication["frames"] == 60
    assert 0.0 <= publication["within_2ms_share"] <= 1.0


def test_a_free_ball_is_sent_with_its_quadrant(tmp_path: Path) -> None:
    quick = tmp_path / "quick.yaml"
    quick.write_text("rules: {stalemate_s: 0.3}\n")  # the ball at rest: a free ball after the grace

    def answer(client: Client, env: Any, k: int) -> None:
        client.send_wheels(False, ALL_STOP)
        client.send_wheels(True, ALL_STOP)

    options = ServeOptions(remote=("home", "away"), lockstep=True, transition_s=0.0)
    played = play(scenario(quick), options, answer, duration_s=1.2)
    names = [FOUL_NAME[f.foul] for f in played.fouls]
    assert names == ["KICKOFF", "GAME_ON", "FREE_BALL", "GAME_ON", "HALT"]
    (free_ball,) = [e for e in played.outcome.result.events if e["kind"] == "free_ball"]
    sx, sy = free_ball["quarter"]
    quadrant = {(1, 1): 1, (-1, 1): 2, (-1, -1): 3, (1, -1): 4}[(sx, sy)]
    command = played.fouls[2]
    assert command.foulQuadrant == quadrant and command.teamcolor == 2  # NONE
    assert command.timestamp == pytest.approx(free_ball["t"])
    mark = free_ball["mark"]
    assert (mark[0] > 0) == (sx > 0) and (mark[1] > 0) == (sy > 0)  # the mark is in that quadrant


def test_two_servers_on_one_host_with_their_own_ports_do_not_interfere() -> None:
    digests: dict[int, str] = {}

    def run(k: int) -> None:
        digests[k] = _scripted_run(4, 12.0)

    threads = [threading.Thread(target=run, args=(k,), daemon=True) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(30.0)
    assert digests[0] == digests[1] == _scripted_run(4, 12.0)
