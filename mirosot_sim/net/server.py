"""``mirosot-sim serve``: a match whose remote teams play over the network (FIRASim + VSSReferee).

One *round* per camera tick: the datagrams that arrived are applied (wheel commands, a
replacement, placements), the match steps one camera tick (:meth:`Match.step`, the remote teams'
commands from the network, the others' from their scenario strategy), the referee's restarts
become ``VSSRef_Command`` datagrams and the new frame goes out as an ``Environment``.

Pacing:

- lockstep: a round starts when every remote team has answered the last frame: each of its
  robots in that frame that it has ever commanded has had a command since the last round (and
  at least one has), in one packet or one packet per robot (FIRASim's "sync with Python", made
  independent of how the answer is split); the first frame goes out at once; while waiting the
  current frame is re-sent at the camera rate; ``idle_step_s`` (None: never) steps without them;
  a team silent for ``give_up_s`` of wall time ends the run. Same seed and same datagrams: the
  same match.
- real time: frame k goes out ``k / (camera_rate * speed)`` wall seconds after the first; the
  tick after it is computed right after, so the commands that arrive while a frame is out apply
  from the tick after the next frame (one tick of command latency); a robot keeps its last
  command.

Restarts (kick-off, free ball, goal kick, penalty kick): the referee places its formation at
once and sends the foul; then a *transition* of ``transition_s`` of simulated time (ended
early once every remote team has sent a placement) during which every robot holds still while
the match clock runs, remote teams' placements are collected, and at its end a legal placement
replaces the team's formation (:mod:`mirosot_sim.net.placement`); then GAME_ON. Every
placement decision is an event (``placement``: ``source`` team or referee, ``reason``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from mirosot_sim.field import Field
from mirosot_sim.geometry import wrap_heading
from mirosot_sim.match.events import Event, EventKind
from mirosot_sim.match.formations import Placement
from mirosot_sim.net import codec
from mirosot_sim.net.codec import FOUL_OF_EVENT, QUADRANT_OF_QUARTER, Rejected
from mirosot_sim.net.colours import YELLOW, Colours
from mirosot_sim.net.endpoints import COMMANDS, Endpoints
from mirosot_sim.net.frames import FrameWriter
from mirosot_sim.net.placement import placement_problems
from mirosot_sim.net.rejections import Rejections
from mirosot_sim.net.session import MatchSession
from mirosot_sim.net.vision_models import EXACT
from mirosot_sim.strategy.commands import Command, CommandLimits, Hold, WheelSpeeds
from mirosot_sim.teams import BALL_ID, team_of

HOLD = Hold()
JITTER_WINDOW_S = 0.002
"""A frame published within this of its due time counts as on time (the benchmark's figure)."""


@dataclass(frozen=True, slots=True)
class ServeOptions:
    """How the server plays (times in wall seconds unless named simulated)."""

    remote: tuple[str, ...]
    colours: Colours = field(default_factory=Colours)
    lockstep: bool = False
    idle_step_s: float | None = None
    give_up_s: float = 30.0
    speed: float = 1.0
    vision_model: str = EXACT  # one of VISION_MODELS
    transition_s: float | None = None  # simulated seconds; None: the config's rules.transition_s


@dataclass
class ServeOutcome:
    """How a served match ended: the match result, the network figures, and why it stopped."""

    result: Any  # MatchResult
    network: dict[str, Any]
    gave_up: str | None = None  # the line naming a silent remote team
    interrupted: bool = False


@dataclass
class _Transition:
    kind: str
    team: str | None  # the team taking the restart (None: free ball)
    ticks_left: int
    placements: dict[str, dict[str, tuple[float, float, float]]] = field(default_factory=dict)


class Server:
    """Plays one match of ``session`` over ``endpoints``; :meth:`run` to the end."""

    def __init__(
        self,
        session: MatchSession,
        options: ServeOptions,
        endpoints: Endpoints,
        rejections: Rejections | None = None,
        clock: Callable[[], float] = time.perf_counter,
        cpu_clock: Callable[[], float] = time.thread_time,
    ) -> None:
        self.session = session
        self.options = options
        self.endpoints = endpoints
        self.rejections = rejections or Rejections()
        self.clock = clock
        self.cpu_clock = cpu_clock  # this thread's processor time: blind to other processes
        self.colours = options.colours
        config = session.config
        self._wheel_radius = config.robot.wheel_radius_m
        self._max_wheel_mps = config.robot.max_wheel_speed_mps  # the physics clamps to it too
        self._dt_wall = 1.0 / config.physics.camera_rate_hz
        transition_s = options.transition_s
        if transition_s is None:
            transition_s = config.rules.transition_s
        self._transition_ticks = round(transition_s * config.physics.camera_rate_hz)
        rules = config.rules
        self._replace_allowed = not (
            rules.kickoff or rules.free_ball or rules.goal_kick or rules.penalty_kick
        )
        # a replacement stays inside the walls, its ball no faster than a robot can hit it
        self._field = Field(config.field)
        self._robot_size = config.robot.size_m
        self._ball_radius = config.ball.diameter_m / 2.0
        self._top_ball_mps = CommandLimits.of(config).ball_speed_mps
        self._pending: dict[str, Command] = {}
        self._ready: set[str] = set()  # the remote teams that answered the last frame
        self._commanded: set[str] = set()  # the remote robots commanded since the last round
        self._known: set[str] = set()  # the remote robots ever commanded
        # a team has answered a frame once each robot of it in that frame that it has ever
        # commanded has a command again
        self._in_frame: dict[str, frozenset[str]] = {
            team: frozenset(rid for rid in session.robot_ids if team_of(rid) == team)
            for team in options.remote
        }
        self._remote = frozenset(options.remote)
        self._replacements: list[codec.DecodedPacket] = []
        self._transition: _Transition | None = None
        now = clock()
        self._last_heard = dict.fromkeys(options.remote, now)
        self._frame = b""
        self._writer = FrameWriter(
            session.robot_ids,
            self.colours,
            config.field,
            config.ball.diameter_m / 2.0,
            source=session.match.scenario.source,
        )
        # (yellowteam, number) -> (team, robot id) of every robot of a remote team
        self._remote_robots = {
            (self.colours.colour_of(team_of(rid)) == YELLOW, Colours.number(rid)): (
                team_of(rid),
                rid,
            )
            for rid in session.robot_ids
            if team_of(rid) in options.remote
        }
        self._lateness_s: list[float] = []
        self._wall_s = 0.0
        self.stats = {
            "frames": 0,
            "frames_resent": 0,
            "referee_commands": 0,
            "rounds": 0,
            "placements": 0,
            "placements_repeated": 0,
            "commands_clipped": 0,
        }
        self._placed: set[str] = set()  # the teams that placed in the last transition
        self._tick_s = 0.0  # wall time in Match.step
        self._tick_cpu_s = 0.0  # processor time in Match.step
        self._cpu_s = 0.0  # processor time of serving
        self._waiting_s = 0.0  # wall time blocked waiting for datagrams (or a frame's due time)

    # --- the whole match ----------------------------------------------------------------------
    def run(self) -> ServeOutcome:
        """Serve until the match is over, a remote team gives up, or Ctrl-C."""
        gave_up: str | None = None
        interrupted = False
        wall0, cpu0 = self.clock(), self.cpu_clock()
        try:
            self._referee_events(self.session.initial_events())
            if self._transition is None:
                self._send_referee("GAME_ON", None)
            self._publish()
            gave_up = self._lockstep() if self.options.lockstep else self._real_time()
        except KeyboardInterrupt:
            interrupted = True
        self._wall_s = self.clock() - wall0
        self._cpu_s = self.cpu_clock() - cpu0
        result = self.session.finish(error="interrupted" if interrupted else gave_up)
        self._send_referee("HALT", None)
        return ServeOutcome(result, self.network(), gave_up, interrupted)

    def _lockstep(self) -> str | None:
        while not self.session.done:
            silent = self._wait_for_commands()
            if silent is not None:
                return silent
            self._round()
        return None

    def _wait_for_commands(self) -> str | None:
        """Block until every remote team is ready (or the idle step is due); re-send the frame at
        the camera rate meanwhile. The line naming a team silent too long, else None."""
        start = self.clock()
        resend_at = start + self._dt_wall
        idle = self.options.idle_step_s
        while not self._all_ready():
            deadline = resend_at if idle is None else min(resend_at, start + idle)
            if self._wait(deadline):
                self._drain()
                if self._all_ready():
                    break
            now = self.clock()  # checked after every wake-up: a flood of junk delays nothing
            silent = self._silent(now)
            if silent is not None:
                return silent
            if idle is not None and now - start >= idle:
                return None
            if now >= resend_at:
                self.endpoints.send_vision(self._frame)
                self.stats["frames_resent"] += 1
                resend_at = now + self._dt_wall
        return None

    def _real_time(self) -> str | None:
        """Frame k goes out k periods after the first; the tick after it is computed at once,
        with the commands that arrived until then."""
        period = self._dt_wall / self.options.speed
        start = self.clock()  # the first frame went out just now
        k = 0
        while not self.session.done:
            self._round(send=False)
            k += 1
            due = start + k * period
            while True:  # looks once even when the tick ran past ``due``
                if self._wait(min(due, self._give_up_at())):
                    self._drain()
                now = self.clock()
                if now >= due:
                    break
                silent = self._silent(now)  # a slow --speed does not delay giving up
                if silent is not None:
                    return silent
            self.endpoints.send_vision(self._frame)  # first: the bookkeeping can wait
            self._lateness_s.append(now - due)
            self.stats["frames"] += 1
            silent = self._silent(now)
            if silent is not None:
                return silent
        return None

    def _wait(self, deadline: float) -> bool:
        """:meth:`Endpoints.wait`, its time counted as waiting."""
        t0 = self.clock()
        ready = self.endpoints.wait(deadline)
        self._waiting_s += self.clock() - t0
        return ready

    def _all_ready(self) -> bool:
        return self._ready >= self._remote

    def _give_up_at(self) -> float:
        """When the remote team heard from longest ago will have been silent too long."""
        return min(self._last_heard.values(), default=math.inf) + self.options.give_up_s

    def _silent(self, now: float) -> str | None:
        for team in self.options.remote:
            if now - self._last_heard[team] > self.options.give_up_s:
                colour = self.colours.colour_of(team)
                return (
                    f"remote team {colour} ({team}) silent for {self.options.give_up_s:g} s "
                    "of wall time: the run ends here"
                )
        return None

    # --- one round ----------------------------------------------------------------------------
    def _round(self, *, send: bool = True) -> None:
        """Apply what arrived, step one camera tick, send the referee's news and (``send``) the
        new frame; it is kept for re-sending (and for real-time pacing) either way."""
        self.stats["rounds"] += 1
        for packet in self._replacements:
            self._replace(packet)
        self._replacements.clear()
        commands: Mapping[str, Command] = {}
        if self._transition is not None:
            self._transition_tick()
        if self._transition is None:
            commands, self._pending = self._pending, {}
        self._ready.clear()
        self._commanded.clear()
        t0, cpu0 = self.clock(), self.cpu_clock()
        events = self.session.step(commands)
        self._tick_s += self.clock() - t0
        self._tick_cpu_s += self.cpu_clock() - cpu0
        self._referee_events(events)
        if send:
            self._publish()
        else:
            self._frame = self._frame_bytes()

    def _publish(self) -> None:
        self._frame = self._frame_bytes()
        self.endpoints.send_vision(self._frame)
        self.stats["frames"] += 1

    def _frame_bytes(self) -> bytes:
        s = self.session
        if self.options.vision_model == EXACT:
            return self._writer.truth(s.ticks, s.snapshot, s.score)
        seen = s.detections.robot_seen.tolist()
        for team in self._in_frame:  # the robots a team's answer covers: those in the frame
            self._in_frame[team] = frozenset(
                rid for rid, k in zip(s.robot_ids, seen, strict=True) if k and team_of(rid) == team
            )
        return self._writer.camera(s.ticks, s.detections, s.estimate, s.score)

    # --- input --------------------------------------------------------------------------------
    def _drain(self) -> None:
        for stream, data in self.endpoints.drain():
            if stream == COMMANDS:
                self._on_packet(data)
            else:
                self._on_placement(data)

    def _reject(self, r: Rejected) -> None:
        self.rejections.add(r.reason, r.detail)

    def _team_robot(self, yellow: bool, number: int) -> tuple[str, str] | None:
        """The team and id of a remote team's robot, or None (counted) for another colour's or
        an unknown one."""
        found = self._remote_robots.get((yellow, number))
        if found is None:
            team = self.colours.team_of_yellow(yellow)
            if team not in self.options.remote:
                self.rejections.add(codec.OTHER_COLOUR, f"robot {number} of {team}")
            else:
                colour = self.colours.colour_of(team)
                self.rejections.add(codec.UNKNOWN_ROBOT, f"{colour} {number}")
            return None
        self._last_heard[found[0]] = self.clock()
        return found

    def _robot(self, yellow: bool, number: int) -> str | None:
        """The id of a remote team's robot, or None (counted): see :meth:`_team_robot`."""
        found = self._team_robot(yellow, number)
        return None if found is None else found[1]

    def _robot_poses(
        self, places: Iterable[codec.RobotPlace]
    ) -> dict[str, tuple[float, float, float]]:
        """The poses of a placement or replacement by robot id (headings wrapped to (-pi, pi]);
        robots not of a remote team left out (counted)."""
        robots = {}
        for r in places:
            rid = self._robot(r.yellow, r.number)
            if rid is not None:
                robots[rid] = (r.x, r.y, wrap_heading(r.theta))
        return robots

    def _on_packet(self, data: bytes) -> None:
        decoded = codec.decode_packet(data)
        if isinstance(decoded, Rejected):
            self._reject(decoded)
            return
        for r in decoded.rejected:
            self._reject(r)
        radius, top = self._wheel_radius, self._max_wheel_mps
        for c in decoded.commands:
            found = self._team_robot(c.yellow, c.number)
            if found is not None:  # clipped to the wheels' limit (counted): Match.step refuses more
                team, rid = found
                left, right = c.left_rad_s * radius, c.right_rad_s * radius
                if not (-top <= left <= top and -top <= right <= top):
                    self.stats["commands_clipped"] += 1
                    left, right = min(max(left, -top), top), min(max(right, -top), top)
                self._pending[rid] = WheelSpeeds(left, right)
                self._commanded.add(rid)
                self._known.add(rid)
                if self._commanded >= self._known & self._in_frame[team]:
                    self._ready.add(team)
        if decoded.has_replacement:
            self._replacements.append(decoded)

    def _on_placement(self, data: bytes) -> None:
        decoded = codec.decode_placement(data)
        if isinstance(decoded, Rejected):
            self._reject(decoded)
            return
        for rejected in decoded.rejected:
            self._reject(rejected)
        team = self.colours.team_of(decoded.colour)
        if team not in self.options.remote:
            self.rejections.add(codec.OTHER_COLOUR, f"placement of {decoded.colour}")
            return
        self._last_heard[team] = self.clock()
        if self._transition is None:
            if team in self._placed:  # again after its transition: it has not read GAME_ON yet
                self.stats["placements_repeated"] += 1
            else:
                self.rejections.add(codec.PLACEMENT_REFUSED, "no restart is waiting for placements")
            return
        self.stats["placements"] += 1  # within a transition the last one counts
        self._transition.placements[team] = self._robot_poses(decoded.robots)

    def _replace(self, packet: codec.DecodedPacket) -> None:
        """A ``Packet.replace``: honoured only where the referee runs no restarts."""
        if not self._replace_allowed:
            self.rejections.add(
                codec.REPLACE_REFUSED, "the referee alone places robots and ball in this match"
            )
            return
        robots = {}
        for rid, (x, y, theta) in self._robot_poses(packet.robots).items():
            reach = 0.5 * self._robot_size * (abs(math.cos(theta)) + abs(math.sin(theta)))
            if self._field.contains(x, y, reach):
                robots[rid] = (x, y, theta)
            else:
                where = f"({x:.3g}, {y:.3g}) m"
                self.rejections.add(codec.OUTSIDE_WORLD, f"{rid} at {where}, not inside the walls")
        ball = packet.ball
        if ball is not None and not self._ball_in_world(ball):
            ball = None
        if not robots and ball is None:
            return
        ball_row = None if ball is None else (ball.x, ball.y, ball.vx, ball.vy)
        self.session.place(robots, ball_row)
        detail: dict[str, Any] = {"robots": {rid: list(p) for rid, p in sorted(robots.items())}}
        if ball_row is not None:
            detail[BALL_ID] = list(ball_row)
        self.session.record(Event(self.session.t_s, EventKind.REPLACEMENT, None, detail))

    def _ball_in_world(self, ball: codec.BallPlace) -> bool:
        """Whether a replacement's ball is inside the walls and no faster than a hit (else
        counted as ``outside_world``)."""
        if not self._field.contains(ball.x, ball.y, self._ball_radius):
            where = f"({ball.x:.3g}, {ball.y:.3g}) m"
            self.rejections.add(codec.OUTSIDE_WORLD, f"ball at {where}, not inside the walls")
            return False
        speed = math.hypot(ball.vx, ball.vy)
        if speed > self._top_ball_mps:
            self.rejections.add(
                codec.OUTSIDE_WORLD,
                f"ball at {speed:.3g} m/s, faster than a robot can hit it "
                f"({self._top_ball_mps:g} m/s)",
            )
            return False
        return True

    # --- the referee --------------------------------------------------------------------------
    def _send_referee(self, foul: str, colour: str | None, quadrant: int = 0) -> None:
        s = self.session
        self.endpoints.send_referee(codec.encode_referee(foul, colour, s.t_s, s.half, quadrant))
        self.stats["referee_commands"] += 1

    def _referee_events(self, events: Iterable[Event]) -> None:
        for e in events:
            kind = str(e.kind)
            if kind in FOUL_OF_EVENT:
                quarter = e.detail.get("quarter")
                quadrant = QUADRANT_OF_QUARTER[tuple(quarter)] if quarter else 0
                colour = None if e.team is None else self.colours.colour_of(e.team)
                self._send_referee(FOUL_OF_EVENT[kind], colour, quadrant)
                self._begin_transition(kind, e.team)
            elif kind == EventKind.FULL_TIME:
                self._end_transition(apply=False)

    def _begin_transition(self, kind: str, team: str | None) -> None:
        self._end_transition(apply=False)  # a restart during a transition supersedes it
        self._placed = set()
        self.session.hold(self.session.robot_ids)
        self._transition = _Transition(kind, team, self._transition_ticks)
        self._pending.clear()

    def _transition_tick(self) -> None:
        """At the start of a round: end the transition when its time is over or every remote
        team has placed, else hold this tick too."""
        t = self._transition
        assert t is not None
        if t.ticks_left <= 0 or all(team in t.placements for team in self.options.remote):
            self._end_transition(apply=True)
            self._send_referee("GAME_ON", None)
        else:
            t.ticks_left -= 1

    def _end_transition(self, *, apply: bool) -> None:
        t = self._transition
        if t is None:
            return
        self._transition = None
        self.session.release()
        self._placed = set(t.placements)
        if apply:
            applied: dict[str, tuple[float, float, float]] = {}  # the placements used so far
            for team in self.options.remote:
                applied.update(self._team_placement(t, team, applied))
            # robots not commanded during the transition stand until their team commands them
            holds: dict[str, Command] = {
                rid: HOLD for rid in self.session.robot_ids if team_of(rid) in self.options.remote
            }
            self._pending = {**holds, **self._pending}

    def _team_placement(
        self, t: _Transition, team: str, applied: Mapping[str, tuple[float, float, float]]
    ) -> Mapping[str, tuple[float, float, float]]:
        """Use ``team``'s placement if legal (judged with the placements ``applied`` already
        standing for their robots), else keep the referee's formation; an event. The poses
        used (none when the formation stays)."""
        s = self.session
        robots = t.placements.get(team)
        used: Mapping[str, tuple[float, float, float]] = {}
        if robots is None:
            detail = {"source": "referee", "reason": "no placement from the team"}
        else:
            snap = s.snapshot
            formation = Placement(
                {
                    rid: applied.get(rid, tuple(p))
                    for rid, p in zip(snap.robot_ids, snap.robot_pose.tolist(), strict=True)
                },
                tuple(snap.ball_position.tolist()),
            )
            problems = placement_problems(s.referee, t.kind, t.team, team, formation, robots)
            if problems:
                detail = {"source": "referee", "reason": "; ".join(problems)}
            else:
                s.place(robots, None)
                used = robots
                detail = {"source": "team", "reason": "legal"}
        detail["restart"] = t.kind
        s.record(Event(s.t_s, EventKind.PLACEMENT, team, detail))
        return used

    # --- figures ------------------------------------------------------------------------------
    def network(self) -> dict[str, Any]:
        """The network figures of the run (the ``network`` entry of the result)."""
        out: dict[str, Any] = {
            "remote": {team: self.colours.colour_of(team) for team in self.options.remote},
            "lockstep": self.options.lockstep,
            "wall_time_s": round(self._wall_s, 4),  # from the first frame to the end
            # where the wall time went: stepping the match, blocked waiting, the rest (frames,
            # datagrams in and out, referee commands)
            "time_s": {
                "tick": round(self._tick_s, 4),
                "waiting": round(self._waiting_s, 4),
                "network": round(max(self._wall_s - self._tick_s - self._waiting_s, 0.0), 4),
            },
            # the processor time of the same (waiting takes next to none): on a busy machine,
            # wall time also counts the time the server was runnable but another process ran
            "cpu_s": {
                "tick": round(self._tick_cpu_s, 4),
                "network": round(max(self._cpu_s - self._tick_cpu_s, 0.0), 4),
            },
            **self.stats,
            "ignored": dict(self.rejections.counts),
            "ignored_total": self.rejections.total,
        }
        if self._lateness_s:
            late = sorted(abs(x) for x in self._lateness_s)
            n = len(late)
            out["publication"] = {
                "frames": n,
                "within_2ms_share": round(sum(x <= JITTER_WINDOW_S for x in late) / n, 4),
                "median_ms": round(1e3 * late[n // 2], 3),
                "p99_ms": round(1e3 * late[min(n - 1, math.ceil(0.99 * n) - 1)], 3),
                "max_ms": round(1e3 * late[-1], 3),
            }
        return out
