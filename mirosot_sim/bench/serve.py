"""Serve benchmark: ``mirosot-sim serve`` with a remote team on this machine (loopback only).

Two figures, printed as one JSON object:

1. lockstep: the default 3v3 scenario with home remote, driven by a minimal Python client in
   its own process (it reads each new frame, steers its three robots at the ball with wheel
   speeds, sends one command packet per frame); simulated seconds per wall second. Floor: 20x.
   The milliseconds of a round split into the server's tick (``Match.step``), the server's
   network work (the frame's bytes, sending, reading and decoding the commands, the referee)
   and the wait for the client, of which the client's own work on a frame is a part (the rest:
   loopback delivery and waking the two processes); and the processor time of the server's
   tick and network work (on a busy machine the wall figures also hold the time the server
   was ready to run while other processes, the client among them, had the processors).
2. real time (no lockstep) at the camera rate, 60 Hz: how late each frame goes out after its due
   time; the share within 2 ms. Floor: 95%.

Every datagram goes to 127.0.0.1 (ports chosen free at start).
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

FLOOR_LOCKSTEP_REAL_TIME_FACTOR = 20.0
FLOOR_WITHIN_2MS_SHARE = 0.95
SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "kickoff_3v3.yaml"
WHEEL_RADIUS_M = 0.02  # the default robot's: the client's wheel speeds are in rad/s


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="bench serve", description=__doc__)
    parser.add_argument("--scenario", default=str(SCENARIO))
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--lockstep-s", type=float, default=30.0, help="simulated s, lockstep")
    parser.add_argument("--real-time-s", type=float, default=10.0, help="wall s, real time")
    parser.add_argument(
        "--vision-model",
        choices=("exact", "camera"),
        default="exact",
        help="what the frames show (serve's --vision-model; default exact, as serve's)",
    )
    parser.add_argument(
        "--client", nargs=2, type=int, metavar=("VISION", "COMMANDS"), help=argparse.SUPPRESS
    )  # run as the client process
    args = parser.parse_args(argv)
    if args.client:
        return client(*args.client)

    lockstep = _lockstep(args)
    real_time = _real_time(args)
    out: dict[str, Any] = {
        "benchmark": "serve",
        "lockstep": lockstep,
        "real_time": real_time,
        "floor_lockstep_real_time_factor": FLOOR_LOCKSTEP_REAL_TIME_FACTOR,
        "floor_within_2ms_share": FLOOR_WITHIN_2MS_SHARE,
        "meets_floor": lockstep["real_time_factor"] >= FLOOR_LOCKSTEP_REAL_TIME_FACTOR
        and real_time["within_2ms_share"] >= FLOOR_WITHIN_2MS_SHARE,
        "vision_model": args.vision_model,
        "python": platform.python_version(),
    }
    print(json.dumps(out))
    return 0


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _serve(
    args: argparse.Namespace, *, lockstep: bool, duration_s: float, vision: int, give_up_s: float
) -> Any:
    from mirosot_sim.match.scenario import load_scenario
    from mirosot_sim.net.endpoints import StreamAddresses
    from mirosot_sim.net.rejections import Rejections
    from mirosot_sim.net.run import serve
    from mirosot_sim.net.server import ServeOptions
    from mirosot_sim.net.sockets import Address

    addresses = StreamAddresses(
        Address("127.0.0.1", vision),
        Address("127.0.0.1", _free_port()),
        args.commands,
        _free_port(),
    )
    options = ServeOptions(
        remote=("home",), lockstep=lockstep, give_up_s=give_up_s, vision_model=args.vision_model
    )
    return serve(
        load_scenario(args.scenario),
        options,
        addresses,
        seed=args.seed,
        duration_s=duration_s,
        rejections=Rejections(interval_s=3600.0),
    )


def _lockstep(args: argparse.Namespace) -> dict[str, Any]:
    vision, args.commands = _free_port(), _free_port()
    command = [
        sys.executable,
        "-m",
        "mirosot_sim.bench.serve",
        "--client",
        str(vision),
        str(args.commands),
    ]
    with subprocess.Popen(command, stdout=subprocess.PIPE, text=True) as process:
        try:
            time.sleep(0.5)  # the client binds its port (a frame sent before is re-sent anyway)
            outcome = _serve(
                args, lockstep=True, duration_s=args.lockstep_s, vision=vision, give_up_s=10.0
            )
        finally:
            process.terminate()
            report, _ = process.communicate(timeout=10.0)
    client_busy_s = json.loads(report.strip().splitlines()[-1])["busy_s"] if report else 0.0
    result, network = outcome.result, outcome.network
    wall = network["wall_time_s"]  # serving only: not the imports and the set-up
    rounds = max(network["rounds"], 1)
    spent = network["time_s"]
    return {
        "sim_time_s": round(result.sim_time_s, 3),
        "wall_time_s": round(wall, 3),
        "real_time_factor": round(result.sim_time_s / wall, 2),
        "ms_per_round": round(1e3 * wall / rounds, 4),
        "ms_per_round_split": {
            "server_tick": round(1e3 * spent["tick"] / rounds, 4),
            "server_network": round(1e3 * spent["network"] / rounds, 4),
            "wait_for_client": round(1e3 * spent["waiting"] / rounds, 4),
            "of_which_client_work": round(1e3 * client_busy_s / rounds, 4),
            # processor time: what the server's parts cost whatever else the machine runs
            "server_tick_cpu": round(1e3 * network["cpu_s"]["tick"] / rounds, 4),
            "server_network_cpu": round(1e3 * network["cpu_s"]["network"] / rounds, 4),
        },
        "frames_resent": network["frames_resent"],
        # what the match's own ticks had to do (the vision model changes the client's play)
        "planner_calls": result.metrics["planner_calls"],
        "robot_collisions": result.metrics["robot_collisions"],
        "gave_up": outcome.gave_up,
        "score": result.score,
        "events": len(result.events),
    }


def _real_time(args: argparse.Namespace) -> dict[str, Any]:
    """Real time with a listener but nobody commanding: the remote team holds still (and does
    not give up within the run)."""
    args.commands = _free_port()
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as listener:  # frames land here
        listener.bind(("127.0.0.1", 0))
        outcome = _serve(
            args,
            lockstep=False,
            duration_s=args.real_time_s,
            vision=listener.getsockname()[1],
            give_up_s=args.real_time_s + 30.0,
        )
    return {"seconds": args.real_time_s, **outcome.network["publication"]}


def client(vision_port: int, commands_port: int) -> int:
    """The minimal remote team: every new frame, each blue robot turns towards the ball and
    drives at it (wheel speeds in rad/s). Ended by SIGTERM, it prints the wall time it spent on
    frames (from a frame's arrival to its answer sent) as JSON."""
    from mirosot_sim.net import messages

    def stop(signum: int, frame: object) -> None:
        raise SystemExit(0)

    signal.signal(signal.SIGTERM, stop)
    vision = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    vision.bind(("127.0.0.1", vision_port))
    vision.settimeout(1.0)  # a blocking read: one system call per frame
    out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    target = ("127.0.0.1", commands_port)
    last_step, busy_s = -1, 0.0
    deadline = time.monotonic() + 600.0  # bounded: the bench ends it long before
    try:
        while time.monotonic() < deadline:
            try:
                data = vision.recv(2048)
            except TimeoutError:
                continue
            t0 = time.perf_counter()
            env = messages.Environment.FromString(data)
            if env.step != last_step:  # else a re-sent frame: answered already
                last_step = env.step
                out.sendto(_answer(messages.Packet(), env), target)
            busy_s += time.perf_counter() - t0
    finally:
        print(json.dumps({"busy_s": busy_s}), flush=True)
    return 0


def _answer(packet: Any, env: Any) -> bytes:
    """The command packet of the minimal team for frame ``env``."""
    ball = env.frame.ball
    for robot in env.frame.robots_blue:
        bearing = math.atan2(ball.y - robot.y, ball.x - robot.x) - robot.orientation
        turn = math.atan2(math.sin(bearing), math.cos(bearing))
        v, w = 0.6 * max(math.cos(turn), 0.0), 4.0 * turn  # m/s, rad/s
        left, right = (v - 0.033 * w) / WHEEL_RADIUS_M, (v + 0.033 * w) / WHEEL_RADIUS_M
        packet.cmd.robot_commands.add(
            id=robot.robot_id, yellowteam=False, wheel_left=left, wheel_right=right
        )
    data: bytes = packet.SerializeToString()
    return data


if __name__ == "__main__":
    raise SystemExit(main())
