"""``tm-tui ik``: every inverse-kinematics branch of the TeachMover for a tip pose."""

from __future__ import annotations

import argparse
import math

from tm_tui.commands import arguments
from tm_tui.commands.common import console, fixed, load_profile_arg, print_json
from tm_tui.exit_codes import EXIT_OK, EXIT_UNREACHABLE

ORDER = 20
GLOBAL_OPTIONS = {"profile": None}


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "ik",
        help="inverse kinematics: every joint solution for a tip pose",
        description="Print every valid joint configuration (degrees) placing the tip at x,y,z "
        "mm with the given pitch to ground and roll, or why there is none. "
        "Exit code 3 when the pose is unreachable.",
    )
    p.add_argument(
        "--xyz",
        required=True,
        type=arguments.number_list(3, "coordinates"),
        metavar="X,Y,Z",
        help="tip position in mm, e.g. 300,0,150",
    )
    p.add_argument(
        "--pitch", type=arguments.finite, default=0.0, help="pitch to ground, deg (default 0)"
    )
    p.add_argument("--roll", type=arguments.finite, default=0.0, help="roll, deg (default 0)")
    p.add_argument(
        "--near",
        type=arguments.number_list(5, "joint values"),
        metavar="Q1,...,Q5",
        help="order the solutions by closeness to these joints (deg)",
    )
    p.add_argument("--json", action="store_true", help="machine-readable output")
    return p


def run(args: argparse.Namespace) -> int:
    from tm_tui.core.errors import UnreachableError
    from tm_tui.core.teachmover import TeachMover

    arm = TeachMover(load_profile_arg(args))
    x, y, z = args.xyz
    near = [math.radians(v) for v in args.near] if args.near else None
    target = {"xyz_mm": [x, y, z], "pitch_deg": args.pitch, "roll_deg": args.roll}
    try:
        sols = arm.ik(x, y, z, math.radians(args.pitch), math.radians(args.roll), current=near)
    except UnreachableError as exc:
        if args.json:
            print_json(
                {
                    "target": target,
                    "reachable": False,
                    "reason": exc.reason,
                    "message": str(exc),
                    "solutions": [],
                }
            )
        else:
            console().print(f"[yellow]unreachable[/]: {exc}")
        return EXIT_UNREACHABLE
    names = arm.joint_names
    if args.json:
        print_json(
            {
                "target": target,
                "reachable": True,
                "solutions": [
                    {
                        "branch": s.branch,
                        "q_deg": list(s.q_deg),
                        "joints_deg": dict(zip(names, s.q_deg, strict=True)),
                    }
                    for s in sols
                ],
            }
        )
        return EXIT_OK
    from rich.table import Table

    table = Table(
        title=f"IK for x={x:g} y={y:g} z={z:g} mm, pitch {args.pitch:g}, roll {args.roll:g} deg"
    )
    table.add_column("#", justify="right")
    table.add_column("branch")
    for n in names:
        table.add_column(f"{n} (deg)", justify="right")
    for i, s in enumerate(sols, start=1):
        table.add_row(str(i), s.branch, *(fixed(v) for v in s.q_deg))
    console().print(table)
    return EXIT_OK
