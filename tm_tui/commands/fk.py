"""``tm-tui fk``: forward kinematics of the TeachMover or of any D-H table file."""

from __future__ import annotations

import argparse
import math

from tm_tui.commands import arguments
from tm_tui.commands.common import (
    UsageError,
    console,
    fail_usage,
    fixed,
    load_profile_arg,
    matrix_text,
    print_json,
)
from tm_tui.exit_codes import EXIT_OK

ORDER = 10
GLOBAL_OPTIONS = {"profile": "arm profile TOML for the TeachMover (not with --dh)"}


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "fk",
        help="forward kinematics: pose and every frame for joint values",
        description="Print the tip pose and every frame's transform for the given joint values "
        "(degrees for revolute joints, mm for prismatic ones).",
    )
    p.add_argument(
        "--q",
        required=True,
        type=arguments.number_list(what="joint values"),
        metavar="Q1,Q2,...",
        help="joint values, e.g. 0,10,-20,5,0",
    )
    p.add_argument(
        "--dh",
        metavar="FILE",
        type=arguments.file_name,
        help="a D-H table file (default: the TeachMover)",
    )
    p.add_argument("--json", action="store_true", help="machine-readable output")
    return p


def run(args: argparse.Namespace) -> int:
    from tm_tui.core.dhfile import load_dh
    from tm_tui.core.errors import DHFileError, ProfileError
    from tm_tui.core.teachmover import TeachMover

    if args.dh is not None and args.profile is not None:
        return fail_usage("--dh gives the arm and --profile the TeachMover's profile: choose one")
    try:
        if args.dh is not None:
            chain = load_dh(args.dh)
            arm = None
        else:
            arm = TeachMover(load_profile_arg(args))
            chain = arm.chain
    except (DHFileError, ProfileError, UsageError) as exc:
        return fail_usage(str(exc))
    if len(args.q) != chain.n:
        return fail_usage(
            f"--q needs {chain.n} joint values for {chain.name or 'this arm'}, got {len(args.q)}"
        )
    q = [
        math.radians(v) if lk.is_revolute else v for v, lk in zip(args.q, chain.links, strict=True)
    ]
    frames = chain.fkine_all(q)
    T = chain.fkine(q)
    limits = chain.within_limits(q)
    out = {
        "arm": chain.name,
        "convention": chain.convention,
        "q": list(args.q),
        "within_limits": bool(limits),
        "limit_message": None if limits else limits.message,
        "tip_mm": [float(v) for v in T[:3, 3]],
        "pose": T.tolist(),
        "frames": [
            {"frame": i, "name": "base" if i == 0 else chain.joint_name(i - 1), "T": F.tolist()}
            for i, F in enumerate(frames)
        ],
    }
    if arm is not None:
        pose = arm.pose(q)
        out["pitch_deg"] = math.degrees(pose.pitch)
        out["roll_deg"] = math.degrees(pose.roll)
    if args.json:
        print_json(out)
        return EXIT_OK

    from rich.table import Table

    con = console()
    x, y, z = out["tip_mm"]
    title = f"{chain.name or 'D-H chain'} ({chain.convention} D-H)"
    con.print(f"[bold]{title}[/]  q = {', '.join(f'{v + 0.0:g}' for v in args.q)}")
    line = f"tip  x = {fixed(x)} mm   y = {fixed(y)} mm   z = {fixed(z)} mm"
    if arm is not None:
        line += f"   pitch = {fixed(out['pitch_deg'])} deg   roll = {fixed(out['roll_deg'])} deg"
    con.print(line)
    if not limits:
        con.print(f"[yellow]outside the joint limits: {limits.message}[/]")
    table = Table(title="frames (base to tool), T_0i", show_lines=True)
    table.add_column("i", justify="right")
    table.add_column("frame")
    table.add_column("transform T_0i (mm)", no_wrap=True)
    for f, F in zip(out["frames"], frames, strict=True):
        table.add_row(str(f["frame"]), f["name"], matrix_text(F))
    con.print(table)
    return EXIT_OK
