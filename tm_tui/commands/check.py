"""``tm-tui check FILE``: is a waypoint program valid and safe for the arm?"""

from __future__ import annotations

import argparse

from tm_tui.commands.common import print_json
from tm_tui.commands.program_io import add_file_argument, load_checked
from tm_tui.exit_codes import EXIT_FAILED, EXIT_OK

ORDER = 30
GLOBAL_OPTIONS = {"profile": None}


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "check",
        help="check a waypoint program: values, joint ranges, collisions, memory",
        description="Load a waypoint program and check every waypoint and every move between "
        "them against the arm profile (joint ranges, speeds, collisions with the table and "
        "the arm itself), and whether it fits the arm's memory. Exit code 1 when a check "
        "fails, 2 for a bad file.",
    )
    add_file_argument(p)
    p.add_argument("--json", action="store_true", help="machine-readable output")
    return p


def line_lines(profile, program) -> list[str]:
    """One line per line move: its length, pieces, how close the executed path keeps to it."""
    from tm_tui.core.line_move import LinePlan, line_plans

    out = []
    tol = profile.lines.tolerance_mm
    for i, plan in line_plans(profile, program).items():
        if isinstance(plan, LinePlan):
            out.append(
                f"line move {i} -> {i + 1}: {plan.length_mm:.0f} mm at {plan.tip_speed:g} mm/s "
                f"in {plan.pieces} piece{'s' * (plan.pieces != 1)} (stored steps), the tip "
                f"within {plan.stray_mm:.2f} mm of the line (tolerance {tol:g} mm)"
            )
        else:
            out.append(f"line move {i} -> {i + 1}: REFUSED: {plan}")
    return out


def run(args: argparse.Namespace) -> int:
    from tm_tui.core.plan import format_seconds, program_seconds
    from tm_tui.core.program import pose_of, stored_step_count
    from tm_tui.core.teachmover import TeachMover

    checked = load_checked(args)
    profile, program, report, loop = checked.profile, checked.program, checked.report, checked.loop
    arm = TeachMover(profile)
    seconds = program_seconds(profile, program)
    n, cap = len(program.waypoints), profile.program_steps
    stored = stored_step_count(profile, program)
    fits = stored <= cap
    from tm_tui.core.line_move import piece_counts

    pieces = piece_counts(profile, program)
    if args.json:
        print_json(
            {
                "file": args.file,
                "name": program.name,
                "profile": program.profile,
                "ok": checked.ok,
                "waypoints": [
                    {
                        "number": i + 1,
                        "kind": r.kind,
                        "message": r.message,
                        "pose": dict(
                            zip(
                                ("x_mm", "y_mm", "z_mm", "ground_pitch_deg", "tip_roll_deg"),
                                pose_of(wp, arm),
                                strict=True,
                            )
                        ),
                        "speed": program.speed_of(i),
                        "move": wp.move,
                        "stored_steps": pieces[i],
                        "note": wp.note,
                    }
                    for i, (wp, r) in enumerate(
                        zip(program.waypoints, report.waypoints, strict=True)
                    )
                ],
                "segments": [{"kind": r.kind, "message": r.message} for r in report.segments],
                "loop": {"kind": loop.kind, "message": loop.message},
                "run_seconds": seconds,
                "fits_memory": fits,
                "stored_steps": stored,
                "memory_steps": cap,
            }
        )
        return EXIT_OK if checked.ok else EXIT_FAILED
    print(f"{program.name}: {n} waypoints, {args.file}")
    for line in checked.lines():
        print(line)
    for line in line_lines(profile, program):
        print(line)
    if seconds is not None:
        print(f"run time about {format_seconds(seconds)} (speed model of {profile.name})")
    lines = f" ({n} waypoints, line moves in pieces)" if stored != n else ""
    if fits:
        print(f"fits the arm's memory: {stored} of {cap} steps{lines}")
    else:
        what = f"{n} waypoints" if stored == n else f"{stored} stored steps for {n} waypoints"
        print(f"too long for the arm's memory ({what}, {cap} steps): run it online")
    if checked.ok:
        print("ok: safe to run")
    else:
        why = report.summary if not report.ok else "the loop move back home"
        print(f"FAILED ({why}): fix what is marked above before running")
    return EXIT_OK if checked.ok else EXIT_FAILED
