"""``mirosot-sim plan``: plan one Bezier path and print it (a summary, or ``--json``), or plot it.

SI units on the command line (m, m/s, m/s²) and angles in degrees; the limits default to the
config's planner section (``--config FILE`` to take them from an override file). Bad arguments
are one line and exit status 2 (every number within bounds: speeds up to ``MAX_SPEED_MPS``,
accelerations up to ``MAX_ACCEL_MPS2``, lengths and coordinates up to ``MAX_LENGTH_M``,
``--samples`` in ``SAMPLES_RANGE``; ``--plot`` checked writable first); an infeasible plan
is still printed (with ``feasible: false`` and the reasons) and the command succeeds: the
plan is the answer.

``--obstacle X,Y[,VX,VY[,RADIUS]]`` (repeatable) places other robots (m, m/s; radius r_ob,
default the smallest circle round a 7.5 cm robot) and applies the obstacle avoidance of
Section 6 against them and the field boundary (``--avoid`` for the boundary alone). The
top-level keys still describe the first plan; ``avoidance`` describes the plan the robot would
follow: the scheme that fired, its safety, the extra length and time, the smallest clearance to
every obstacle and to the boundary.
"""

from __future__ import annotations

import argparse
import json
import math
import re
from typing import Any

from mirosot_sim.errors import InputError

SOURCE = "<command line>"
#: Bounds of the numeric options (beyond them the numbers mean nothing for a small robot on a
#: 2.2 m field, and the arithmetic overflows): speeds (m/s), accelerations (m/s^2), lengths and
#: coordinates (m), samples along the path (those of the config's planner.samples).
MAX_SPEED_MPS = 100.0
MAX_ACCEL_MPS2 = 10_000.0
MAX_LENGTH_M = 100.0
SAMPLES_RANGE = (16, 100_000)
#: What ``--plot`` can write (matplotlib's formats, by file name ending).
PLOT_SUFFIXES = (".png", ".pdf", ".svg", ".eps", ".ps", ".jpg", ".jpeg", ".tif", ".tiff", ".webp")


def register(sub: Any) -> None:
    p = sub.add_parser(
        "plan",
        help="plan a Bezier path from a robot pose to a hit point and show it",
        description="Plan a Bezier path (Jolly et al. 2009) from --start at --v0 to --target at "
        "--vs. Metres, m/s, m/s^2; angles in degrees, counter-clockwise from +x.",
    )
    # "-0.5,1,225" is a value, not an option (Python < 3.13 only knows plain negative numbers)
    p._negative_number_matcher = re.compile(r"^-\.?\d")
    p.add_argument("--start", required=True, metavar="X,Y,HEADING_DEG", help="robot pose P, θ1")
    p.add_argument("--v0", required=True, type=float, metavar="V", help="robot speed at P (m/s)")
    p.add_argument("--target", required=True, metavar="X,Y,HIT_ANGLE_DEG", help="hit point S, θ2")
    p.add_argument("--vs", required=True, type=float, metavar="V", help="hit speed at S (m/s)")
    p.add_argument("--vmax", type=float, metavar="V", help="speed limit (m/s)")
    p.add_argument("--at-max", type=float, metavar="A", help="tangential limit a_tMax (m/s^2)")
    p.add_argument("--ar-max", type=float, metavar="A", help="radial limit a_rMax (m/s^2)")
    p.add_argument("--method", choices=("paper", "min-time", "fast"), help="how to pick d1, d2")
    p.add_argument("--d1", type=float, metavar="D", help="first polygon side (m), with --d2")
    p.add_argument("--d2", type=float, metavar="D", help="last polygon side (m), with --d1")
    p.add_argument("--samples", type=int, metavar="N", help="samples along the path")
    p.add_argument("--config", metavar="FILE", help="config override file for the defaults")
    p.add_argument(
        "--obstacle",
        action="append",
        default=[],
        metavar="X,Y[,VX,VY[,RADIUS]]",
        help="another robot (m, m/s; repeatable): avoid it (Section 6)",
    )
    p.add_argument(
        "--avoid", action="store_true", help="avoid the field boundary (implied by --obstacle)"
    )
    p.add_argument("--json", action="store_true", help="print the plan as one JSON object")
    p.add_argument(
        "--plot",
        metavar="FILE.png",
        help="write Figs. 12-15 for this plan (8-11 with avoidance); .png, or .pdf / .svg "
        "(vector, for a paper)",
    )
    p.set_defaults(func=run)


def _bad(key: str, message: str) -> InputError:
    return InputError(message, source=SOURCE, key=key)


def parse_pose(text: str, key: str) -> tuple[float, float, float]:
    """``"X,Y,DEG"`` -> (x m, y m, angle rad)."""
    parts = text.split(",")
    if len(parts) != 3:
        raise _bad(key, f"expected X,Y,ANGLE_DEG (three numbers), got {text!r}")
    try:
        x, y, deg = (float(v) for v in parts)
    except ValueError:
        raise _bad(key, f"expected X,Y,ANGLE_DEG (three numbers), got {text!r}") from None
    if not all(math.isfinite(v) for v in (x, y, deg)):
        raise _bad(key, f"expected finite numbers, got {text!r}")
    if max(abs(x), abs(y)) > MAX_LENGTH_M or abs(deg) > 1e6:
        raise _bad(
            key, f"X and Y must be within ±{MAX_LENGTH_M:g} m, the angle ±1e6 deg; got {text!r}"
        )
    return x, y, math.radians(deg)


def parse_obstacle(text: str, key: str = "--obstacle") -> tuple[float, ...]:
    """``"X,Y[,VX,VY[,RADIUS]]"`` -> (x, y[, vx, vy[, radius]]) in m and m/s."""
    parts = text.split(",")
    shape = "expected X,Y or X,Y,VX,VY or X,Y,VX,VY,RADIUS"
    if len(parts) not in (2, 4, 5):
        raise _bad(key, f"{shape}, got {text!r}")
    try:
        values = tuple(float(v) for v in parts)
    except ValueError:
        raise _bad(key, f"{shape} (numbers), got {text!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise _bad(key, f"expected finite numbers, got {text!r}")
    if len(values) == 5 and values[4] < 0.0:
        raise _bad(key, f"the radius must be >= 0 m, got {text!r}")
    if max(abs(v) for v in values[:2] + values[4:]) > MAX_LENGTH_M:
        raise _bad(key, f"positions and radius must be within {MAX_LENGTH_M:g} m, got {text!r}")
    if max((abs(v) for v in values[2:4]), default=0.0) > MAX_SPEED_MPS:
        raise _bad(key, f"velocities must be within {MAX_SPEED_MPS:g} m/s, got {text!r}")
    return values


def _check(value: float | None, key: str, *, positive: bool, most: float) -> None:
    if value is None:
        return
    if not math.isfinite(value) or (value <= 0.0 if positive else value < 0.0) or value > most:
        bound = "> 0" if positive else ">= 0"
        raise _bad(key, f"must be a finite number {bound} and <= {most:g}, got {value!r}")


#: The numeric options: (attribute, positive, largest value).
_LIMITS = (
    ("v0", False, MAX_SPEED_MPS),
    ("vs", False, MAX_SPEED_MPS),
    ("vmax", True, MAX_SPEED_MPS),
    ("at_max", True, MAX_ACCEL_MPS2),
    ("ar_max", True, MAX_ACCEL_MPS2),
    ("d1", True, MAX_LENGTH_M),
    ("d2", True, MAX_LENGTH_M),
)


def check_arguments(args: argparse.Namespace) -> None:
    """Every numeric option within its bounds, the pairs given together, --plot writable."""
    for name, positive, most in _LIMITS:
        _check(getattr(args, name), "--" + name.replace("_", "-"), positive=positive, most=most)
    if (args.d1 is None) != (args.d2 is None):
        missing = "--d2" if args.d2 is None else "--d1"
        raise _bad(missing, "--d1 and --d2 go together: give both or neither")
    if args.d1 is not None and args.method is not None:
        raise _bad("--method", "--d1/--d2 fix the polygon: leave out --method")
    lo, hi = SAMPLES_RANGE
    if args.samples is not None and not lo <= args.samples <= hi:
        raise _bad("--samples", f"must be from {lo} to {hi}, got {args.samples}")
    if args.plot:
        from mirosot_sim.cli.outputs import Output, check_outputs

        if not args.plot.lower().endswith(PLOT_SUFFIXES):
            raise _bad(
                "--plot", f"{args.plot}: the name must end in one of {' '.join(PLOT_SUFFIXES)}"
            )
        check_outputs([Output("--plot", args.plot)], [("--config", args.config or "")])


def run(args: argparse.Namespace) -> int:
    from mirosot_sim.config import default_config, load_config
    from mirosot_sim.planning import Limits, plan_path

    start = parse_pose(args.start, "--start")
    target = parse_pose(args.target, "--target")
    check_arguments(args)

    obstacles = [parse_obstacle(text) for text in args.obstacle]
    config = load_config(args.config) if args.config else default_config()
    planner = config.planner
    limits = Limits(
        args.vmax if args.vmax is not None else planner.vmax_mps,
        args.at_max if args.at_max is not None else planner.at_max_mps2,
        args.ar_max if args.ar_max is not None else planner.ar_max_mps2,
    )
    plan = plan_path(
        start,
        args.v0,
        target,
        args.vs,
        limits,
        method=args.method or planner.method,
        d1=args.d1,
        d2=args.d2,
        samples=args.samples or planner.samples,
    )
    avoided = None
    field = None
    if obstacles or args.avoid:
        from mirosot_sim.field import Field
        from mirosot_sim.planning import AvoidanceSettings, Obstacle, plan_avoiding

        field = Field(config.field)
        avoided = plan_avoiding(
            start,
            args.v0,
            target,
            args.vs,
            limits,
            [Obstacle(*values) for values in obstacles],
            field,
            method=plan.method if plan.method != "given" else "paper",
            settings=AvoidanceSettings.from_config(config),
            samples=args.samples or planner.samples,
            first=plan,
        )
    if args.plot:
        from mirosot_sim.plots.plan_figure import save_plan_figure

        save_plan_figure(plan, args.plot, avoided, field)
    summary = plan.summary()
    if avoided is not None:
        summary["avoidance"] = avoided.summary()
    if args.json:
        if args.plot:
            summary["plot"] = args.plot
        print(json.dumps(summary, indent=2))
    else:
        print(describe(summary))
        if args.plot:
            print(f"figure: {args.plot}")
    return 0


def describe(s: dict[str, Any]) -> str:
    """A short human-readable summary of ``Plan.summary()``."""

    def num(x: float | None, fmt: str) -> str:
        return "inf" if x is None else format(x, fmt)

    lines = [
        f"method {s['method']}: d1 {s['d1_m']:.4f} m, d2 {s['d2_m']:.4f} m, "
        f"length {s['length_m']:.4f} m",
        f"travel time {num(s['travel_time_s'], '.3f')} s; speed at P {s['v_start_mps']:.3f}, "
        f"at S {s['v_end_mps']:.3f}, peak {s['v_peak_mps']:.3f} m/s",
        f"radius: min {num(s['min_radius_m'], '.4f')} m, at P {num(s['start_radius_m'], '.4f')}"
        f" m, at S {num(s['end_radius_m'], '.4f')} m; max a_t "
        f"{s['max_tangential_accel_mps2']:.3f}, a_r {s['max_radial_accel_mps2']:.3f} m/s^2",
    ]
    for k, tp in enumerate(s["turning_points"], start=1):
        lines.append(
            f"turning point {k}: u {tp['u']:.3f} at ({tp['x']:.3f}, {tp['y']:.3f}) m, radius "
            f"{num(tp['radius_m'], '.4f')} m, speed cap {tp['v_max_mps']:.3f} m/s"
        )
    lines.append("feasible: " + ("yes" if s["feasible"] else "no"))
    lines += [f"  {r}" for r in s["reasons"]]
    if not s["converged"]:
        lines.append(f"{s['method']}: did not converge")
    lines += [f"note: {n}" for n in s["notes"]]
    a = s.get("avoidance")
    if a is not None:
        lines.append(
            f"avoidance: {a['scheme']}, {'safe' if a['safe'] else 'NOT safe'}, length "
            f"{a['length_m']:.4f} m ({a['extra_length_m']:+.4f}), travel time "
            f"{num(a['travel_time_s'], '.3f')} s ({num(a['extra_time_s'], '+.3f')})"
            + (f", turn {a['turn_deg']:.1f} deg" if a["turn_deg"] else "")
        )
        for k, o in enumerate(a["obstacles"], start=1):
            lines.append(
                f"  obstacle {k} at ({o['x']:.3f}, {o['y']:.3f}) m: closest "
                f"{o['min_distance_m']:.4f} m at t {o['at_s']:.3f} s, margin r_o {o['r_o_m']:.4f} m"
            )
        b = a["boundary"]
        if b["checked"]:
            lines.append(
                f"  boundary: closest {num(b['min_distance_m'], '.4f')} m, margin r_m "
                f"{b['r_m_m']:.4f} m"
            )
        lines += [f"  {r}" for r in a["reasons"]]
    return "\n".join(lines)
