"""``tm-tui dh``: print a D-H table (a file or a built-in preset) and, at --q, every frame's
matrices; as rich tables, JSON, Markdown, LaTeX or plain text."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from tm_tui.commands import arguments
from tm_tui.commands.common import UsageError, console, fail_usage, print_json
from tm_tui.exit_codes import EXIT_OK

ORDER = 25
GLOBAL_OPTIONS: dict[str, str | None] = {}  # a D-H table is its own arm: no profile, no port


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "dh",
        help="print a D-H table (file or preset) and, with --q, every frame's matrices",
        description="Print the D-H table of any serial arm, from a tm-tui D-H file or a built-in "
        "preset (teachmover, planar2r, planar3r, scara, stanford, puma560). With --q, also the "
        "transform A_i of every frame relative to its parent and the cumulative T_0i. "
        "With no table, list the presets.",
    )
    p.add_argument(
        "table",
        nargs="?",
        type=arguments.file_name,
        metavar="FILE|PRESET",
        help="a D-H table file or a preset",
    )
    p.add_argument(
        "--q",
        type=arguments.number_list(what="joint values"),
        metavar="Q1,Q2,...",
        help="joint values (deg for revolute, mm for prismatic joints), e.g. 0,30,-45,0,0",
    )
    fmt = p.add_mutually_exclusive_group()
    fmt.add_argument("--json", action="store_true", help="machine-readable output")
    fmt.add_argument("--markdown", action="store_true", help="the table in Markdown")
    fmt.add_argument("--latex", action="store_true", help="the table as a LaTeX tabular")
    fmt.add_argument(
        "--text", action="store_true", help="plain text: the m x 4 table and the matrices"
    )
    return p


def resolve(name: str):
    """(chain, source) for a file path or a preset name; a bad file is a ``DHFileError``."""
    from tm_tui.core.dhfile import load_dh
    from tm_tui.core.presets import find_preset, load_preset, preset_keys

    path = Path(name)
    if path.is_file():
        return load_dh(path), str(path)
    preset = find_preset(name)
    if preset is not None:
        return load_preset(preset.key), f"preset {preset.key}"
    if path.suffix or "/" in name or path.exists():
        return load_dh(path), str(path)  # reports "no such file" or "is a folder"
    raise UsageError(
        f"{name!r} is neither a D-H table file nor a preset; presets: {', '.join(preset_keys())}"
    )


def run(args: argparse.Namespace) -> int:
    from tm_tui.core.errors import DHFileError

    if args.table is None:
        return list_presets(args)
    try:
        chain, source = resolve(args.table)
    except (DHFileError, UsageError) as exc:
        return fail_usage(str(exc))
    q = None
    if args.q is not None:
        if len(args.q) != chain.n:
            return fail_usage(
                f"--q needs {chain.n} joint values for {chain.name or 'this arm'} "
                f"(one per frame), got {len(args.q)}"
            )
        q = [
            math.radians(v) if lk.is_revolute else v
            for v, lk in zip(args.q, chain.links, strict=True)
        ]
    from tm_tui.core import dhexport

    if q is not None and not (args.json or args.markdown or args.latex or args.text):
        pass  # the rich view prints its own warning, in place
    elif q is not None:
        limits = chain.within_limits(q)
        if not limits:  # stderr: the export on stdout stays clean for a file or a pipe
            print(f"tm-tui: warning: outside the joint limits: {limits.message}", file=sys.stderr)
    if args.markdown:
        print(dhexport.markdown_table(chain, q), end="")
    elif args.latex:
        print(dhexport.latex_table(chain, q), end="")
    elif args.text:
        home = [0.0] * chain.n if q is None else q
        print(dhexport.table_title(chain, home))
        print(dhexport.params_text(chain, home))
        if q is not None:
            print()
            print(dhexport.matrices_text(chain, q, title=False), end="")
    elif args.json:
        print_json(as_json(chain, source, args.q, q))
    else:
        print_rich(chain, source, q)
    return EXIT_OK


def as_json(chain, source: str, q_user, q) -> dict:
    from tm_tui.core.dhexport import angle_deg, param_rows

    links = []
    for i, lk in enumerate(chain.links, start=1):
        unit = "deg" if lk.is_revolute else "mm"
        row = {
            "frame": i,
            "name": lk.name,
            "joint": lk.joint,
            "d_mm": lk.d,
            "theta_deg": angle_deg(lk.theta),
            "a_mm": lk.a,
            "alpha_deg": angle_deg(lk.alpha),
            f"offset_{unit}": angle_deg(lk.offset) if lk.is_revolute else lk.offset,
            f"q_min_{unit}": None,
            f"q_max_{unit}": None,
        }
        if lk.qlim is not None:
            low, high = lk.qlim
            if lk.is_revolute:
                low, high = angle_deg(low), angle_deg(high)
            row[f"q_min_{unit}"], row[f"q_max_{unit}"] = low, high
        links.append(row)
    out = {
        "name": chain.name,
        "convention": chain.convention,
        "source": source,
        "frames": chain.n,
        "links": links,
    }
    if q is not None:
        limits = chain.within_limits(q)
        frames = chain.fkine_all(q)
        out.update(
            {
                "q": list(q_user),
                "within_limits": bool(limits),
                "limit_message": None if limits else limits.message,
                "params": [[r.d, r.theta, r.a, r.alpha] for r in param_rows(chain, q)],
                "params_columns": ["d_mm", "theta_deg", "a_mm", "alpha_deg"],
                "matrices": [
                    {
                        "frame": i,
                        "name": chain.links[i - 1].name,
                        "A": chain.A(i - 1, q[i - 1]).tolist(),
                        "T": frames[i].tolist(),
                    }
                    for i in range(1, chain.n + 1)
                ],
                "tip_mm": [float(v) for v in frames[-1][:3, 3]],
            }
        )
    return out


def print_rich(chain, source: str, q) -> None:
    from rich.table import Table

    from tm_tui.core.dhexport import (
        CONVENTION_TITLES,
        frame_label,
        limits_text,
        matrix_text,
        num,
        q_text,
        table_cells,
        table_columns,
    )

    con = console()
    title = f"{chain.name or 'D-H chain'} ({CONVENTION_TITLES[chain.convention]}), {chain.n} frames"
    con.print(f"[bold]{title}[/]  [dim]{source}[/]")
    table = Table(title="D-H table" + (f" at q = ({q_text(chain, q)})" if q is not None else ""))
    cols = [("i", "i"), ("name", "name"), ("joint", "joint"), *table_columns(chain.convention)]
    for key, head in cols:
        table.add_column(head, justify="right" if key in ("i", "d", "a") else "left")
    table.add_column("limits", justify="right")
    for cells, lk in zip(table_cells(chain, q), chain.links, strict=True):
        table.add_row(*(cells[k] for k, _ in cols), limits_text(lk))
    con.print(table)
    if q is None:
        con.print("[dim]θi (or di) is the joint variable; pass --q for the matrices[/]")
        return
    limits = chain.within_limits(q)
    if not limits:
        con.print(f"[yellow]outside the joint limits: {limits.message}[/]")
    frames = chain.fkine_all(q)
    con.print("\n[bold]transforms (mm)[/]: A_i is frame i in its parent, T_0i in the base frame")
    for i in range(1, chain.n + 1):
        con.print(f"\n[bold]{frame_label(chain, i)}[/]")
        A, T = matrix_text(chain.A(i - 1, q[i - 1])), matrix_text(frames[i])
        if con.width < 80:  # too narrow for two matrices side by side
            con.print(f"A{i}\n{A}\nT0{i}\n{T}")
            continue
        # two borderless columns of 39 characters: fits an 80-column terminal
        mats = Table(box=None, padding=(0, 1), pad_edge=False, show_edge=False)
        mats.add_column(f"A{i}", no_wrap=True)
        mats.add_column(f"T0{i}", no_wrap=True)
        mats.add_row(A, T)
        con.print(mats)
    x, y, z = (num(v, 3) for v in frames[-1][:3, 3])
    con.print(f"\nlast frame origin  x = {x} mm   y = {y} mm   z = {z} mm")


def list_presets(args: argparse.Namespace) -> int:
    from tm_tui.core.presets import PRESETS, load_preset

    rows = []
    for p in PRESETS:
        chain = load_preset(p.key)
        kinds = "".join("R" if lk.is_revolute else "P" for lk in chain.links)
        rows.append((p, chain.n, kinds))
    if args.json:
        print_json(
            [{"preset": p.key, "title": p.title, "frames": n, "joints": k} for p, n, k in rows]
        )
        return EXIT_OK
    from rich.table import Table

    table = Table(title="built-in D-H presets (tm-tui dh PRESET; editable copies in programs/dh/)")
    for col in ("preset", "arm", "frames", "joints", ""):
        table.add_column(col)
    for p, n, kinds in rows:
        table.add_row(p.key, p.title, str(n), kinds, p.summary)
    console().print(table)
    return EXIT_OK
