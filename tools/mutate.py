"""A small mutation run: plant one realistic bug at a time and see whether the tests catch it.

    .venv/bin/python tools/mutate.py            # every mutant in tools/mutants.py
    .venv/bin/python tools/mutate.py --list     # what they are, without running them
    .venv/bin/python tools/mutate.py --only safety-last-sample steps-elbow-sign -v

Each mutant (tools/mutants.py) names a file, an exact snippet of it, its replacement and the
test files that should catch the change. The tree is copied once to a temporary folder and each
mutant is applied there, one at a time, so the working tree is never touched (a crash or Ctrl+C
cannot leave a bug in the code). Each mutant's tests run with a timeout (a hang counts as
caught). A snippet that no longer occurs exactly once in its file is reported as *stale*: the
code changed under the mutant, which must then be rewritten, never silently skipped.

Exit status: 0 when the kill rate reaches --min-rate (95 % by default) and nothing is stale,
1 otherwise, 2 when the run cannot start (the unmutated tests fail, a bad option).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))

from mutants import MUTANTS, Mutant  # noqa: E402

# what a copy of the tree leaves out: caches (a stale .pyc could hide a mutant), the venv, git
IGNORE = shutil.ignore_patterns(
    ".git", ".venv", "__pycache__", ".pytest_cache", ".hypothesis", ".ruff_cache",
    "*.egg-info", "build", "dist", "*.tm-journal",
)  # fmt: skip

KILLED, SURVIVED, STALE, TIMEOUT, ERROR = "killed", "SURVIVED", "STALE", "killed (timeout)", "ERROR"
EQUIVALENT = "equivalent"  # survived, and tools/mutants.py says why no test can tell


@dataclass(frozen=True)
class Outcome:
    mutant: Mutant
    status: str
    seconds: float
    detail: str = ""  # the first failing test, or why it is stale

    @property
    def caught(self) -> bool:
        return self.status in (KILLED, TIMEOUT)


def copy_tree(dest: Path) -> Path:
    shutil.copytree(ROOT, dest, ignore=IGNORE, symlinks=True)
    return dest


def test_env(tree: Path) -> dict[str, str]:
    """The copy's package first on the path (before the editable install), no bytecode written
    (a mutant and the original can have the same size and mtime second)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(tree), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    env.pop("PYTEST_ADDOPTS", None)
    return env


def run_tests(tree: Path, tests: Sequence[str], timeout: float) -> tuple[int | None, str]:
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]
    try:
        proc = subprocess.run(
            cmd, cwd=tree, env=test_env(tree), capture_output=True, text=True, timeout=timeout
        )
    except subprocess.TimeoutExpired:
        return None, ""
    return proc.returncode, proc.stdout + proc.stderr


def first_failure(output: str) -> str:
    for line in output.splitlines():
        if line.startswith(("FAILED ", "ERROR ")):
            return line.split(" - ")[0]
    return ""


def check_copy_is_imported(tree: Path) -> None:
    code = "import tm_tui; print(tm_tui.__file__)"
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=tree, env=test_env(tree), capture_output=True, text=True
    )
    where = Path(proc.stdout.strip()).resolve()
    if proc.returncode != 0 or tree.resolve() not in where.parents:
        sys.exit(f"mutate: the copy's tm_tui is not the one imported ({where}); stopping")


def run_one(tree: Path, mutant: Mutant, timeout: float) -> Outcome:
    path = tree / mutant.file
    start = time.monotonic()
    try:
        original = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return Outcome(mutant, STALE, 0.0, f"{mutant.file} does not exist any more")
    found = original.count(mutant.original)
    if found != 1:
        why = "no longer in" if found == 0 else f"found {found} times in"
        return Outcome(mutant, STALE, 0.0, f"the snippet is {why} {mutant.file}")
    path.write_text(original.replace(mutant.original, mutant.replacement), encoding="utf-8")
    try:
        rc, output = run_tests(tree, mutant.tests, timeout)
    finally:
        path.write_text(original, encoding="utf-8")
    took = time.monotonic() - start
    if rc is None:
        return Outcome(mutant, TIMEOUT, took, f"no answer within {timeout:g} s")
    if rc == 0:
        if mutant.equivalent:
            return Outcome(mutant, EQUIVALENT, took, mutant.equivalent)
        return Outcome(mutant, SURVIVED, took)
    if rc in (1, 2) and first_failure(output):
        return Outcome(mutant, KILLED, took, first_failure(output))
    if rc == 1:
        return Outcome(mutant, KILLED, took, "the tests failed")
    # 4: bad usage, 5: no tests collected: the mutant's test list is wrong, not the code
    return Outcome(mutant, ERROR, took, (output.strip().splitlines() or ["?"])[-1])


def run_all(mutants: Sequence[Mutant], jobs: int, timeout: float, verbose: bool) -> list[Outcome]:
    base = Path(tempfile.mkdtemp(prefix="tm-tui-mutate-"))
    try:
        trees = [copy_tree(base / f"tree{i}") for i in range(jobs)]
        check_copy_is_imported(trees[0])
        every_test = sorted({t for m in mutants for t in m.tests})
        rc, output = run_tests(trees[0], every_test, timeout * 4)
        if rc != 0:
            print(output[-3000:], file=sys.stderr)
            print("mutate: the tests fail without any mutant; fix them first", file=sys.stderr)
            sys.exit(2)
        queue = list(mutants)
        outcomes: list[Outcome] = []

        def worker(tree: Path) -> None:
            while queue:
                try:
                    mutant = queue.pop(0)
                except IndexError:
                    return
                outcome = run_one(tree, mutant, timeout)
                outcomes.append(outcome)
                if verbose or outcome.status in (SURVIVED, STALE, ERROR):
                    print(line_of(outcome), flush=True)

        with ThreadPoolExecutor(jobs) as pool:
            list(pool.map(worker, trees))
        order = {m.id: i for i, m in enumerate(mutants)}
        return sorted(outcomes, key=lambda o: order[o.mutant.id])
    finally:
        shutil.rmtree(base, ignore_errors=True)


def line_of(o: Outcome) -> str:
    m = o.mutant
    text = f"{o.status:16} {m.id:34} {o.seconds:5.1f} s  {m.file}: {m.what}"
    shown = o.detail and o.status in (SURVIVED, STALE, ERROR, EQUIVALENT)
    return text + (f"\n{'':16} {o.detail}" if shown else "")


def summary(outcomes: Iterable[Outcome], seconds: float) -> tuple[str, float]:
    outcomes = list(outcomes)
    caught = sum(o.caught for o in outcomes)
    survived = [o for o in outcomes if o.status == SURVIVED]
    equivalent = [o for o in outcomes if o.status == EQUIVALENT]
    stale = [o for o in outcomes if o.status == STALE]
    errors = [o for o in outcomes if o.status == ERROR]
    judged = caught + len(survived)
    rate = 100.0 * caught / judged if judged else 0.0
    lines = [
        f"{len(outcomes)} mutants: {caught} killed, {len(survived)} survived, "
        f"{len(equivalent)} equivalent, {len(stale)} stale, {len(errors)} errors; "
        f"kill rate {rate:.1f} % (killed / (killed + survived)) in {seconds:.0f} s"
    ]
    groups = (("survived", survived), ("equivalent", equivalent), ("stale", stale))
    for title, group in (*groups, ("errors", errors)):
        if group:
            lines.append(f"{title}: " + ", ".join(o.mutant.id for o in group))
    return "\n".join(lines), rate


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="tools/mutate.py", description=__doc__.split("\n")[0])
    ap.add_argument("--only", nargs="+", metavar="ID", help="run only these mutants")
    ap.add_argument("--file", help="run only the mutants of files containing this text")
    ap.add_argument("--list", action="store_true", help="list the mutants and stop")
    ap.add_argument("-j", "--jobs", type=int, default=1, help="mutants run at once (default 1)")
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds per mutant (120)")
    ap.add_argument("--min-rate", type=float, default=95.0, help="kill rate needed, %% (95)")
    ap.add_argument("-v", "--verbose", action="store_true", help="print killed mutants too")
    args = ap.parse_args(argv)
    if args.jobs < 1 or args.timeout <= 0:
        ap.error("--jobs must be >= 1 and --timeout > 0")
    ids = [m.id for m in MUTANTS]
    if len(set(ids)) != len(ids):
        ap.error("two mutants share an id in tools/mutants.py")
    chosen = [m for m in MUTANTS if (not args.only or m.id in args.only)]
    if args.only and (unknown := set(args.only) - set(ids)):
        ap.error(f"no such mutant: {', '.join(sorted(unknown))}")
    if args.file:
        chosen = [m for m in chosen if args.file in m.file]
    if not chosen:
        ap.error("no mutant chosen")
    if args.list:
        for m in chosen:
            path = ROOT / m.file
            found = path.read_text(encoding="utf-8").count(m.original) if path.exists() else 0
            mark = "" if found == 1 else "  [STALE: the snippet is not in the file once]"
            print(f"{m.id:34} {m.file}: {m.what}{mark}")
        print(f"{len(chosen)} mutants")
        return 0
    start = time.monotonic()
    outcomes = run_all(chosen, args.jobs, args.timeout, args.verbose)
    text, rate = summary(outcomes, time.monotonic() - start)
    print(text)
    stale = any(o.status in (STALE, ERROR) for o in outcomes)
    return 0 if rate >= args.min_rate and not stale else 1


if __name__ == "__main__":
    sys.exit(main())
