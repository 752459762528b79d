"""Start-up of the ``hmt`` command (issue 13 item 5): whole processes, each command in turn
with ``python -c pass`` (the interpreter and its site packages: the floor no change to hmt
can go under) so that all of them see the same machine.

For each command: wall and CPU seconds (user + sys of the child, from ``os.wait4``), min and
median over ``--repeat`` rounds after one warm-up round, and the median minus the baseline's
(hmt's own share).  The targets: ``hmt --help`` <= 0.3 s and ``hmt simulate
wpg04/walk_forward -o x.mcap`` <= 0.6 s of wall time.  ``--importtime`` adds, per command, the
packages that ``python -X importtime`` finds the most time in (their own time, summed).

The commands run this checkout (``PYTHONPATH``) as ``python -m humoto_cli``, with the
interpreter running this script (``sys.executable``; not a pyenv shim, whose bash adds
~0.08 s to any command).  Run: ``python benchmarks/bench_startup.py [--repeat 9]
[--importtime]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

COMMANDS = [  # (label, arguments after `python`, target wall seconds or None)
    ("python -c pass", ["-c", "pass"], None),
    ("hmt --help", ["-m", "humoto_cli", "--help"], 0.3),
    ("hmt --version", ["-m", "humoto_cli", "--version"], None),
    ("hmt list", ["-m", "humoto_cli", "list"], None),
    ("hmt simulate wpg04/walk_forward -o x.mcap", ["-m", "humoto_cli", "simulate", "wpg04/walk_forward", "-o", "x.mcap"], 0.6),
]


def environment() -> dict[str, str]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}
    env.pop("COLUMNS", None)
    return env


def run_once(args: list[str], cwd: str, env: dict[str, str]) -> tuple[float, float]:
    """(wall, CPU) seconds of one run of ``python ARGS``; its output is discarded."""
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, *args], cwd=cwd, env=env, stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    err = proc.stderr.read()
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise SystemExit(f"python {' '.join(args)}: exit {proc.returncode}\n{err.decode(errors='replace')}")
    return wall, usage.ru_utime + usage.ru_stime


def importtime(args: list[str], cwd: str, env: dict[str, str], top: int) -> list[tuple[str, float]]:
    """The ``top`` packages (humoto_cli by subpackage) by their modules' own import time, ms."""
    proc = subprocess.run([sys.executable, "-X", "importtime", *args], cwd=cwd, env=env, stdin=subprocess.DEVNULL,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, check=True)
    own: Counter[str] = Counter()
    for line in proc.stderr.splitlines():
        if not line.startswith("import time:") or "self [us]" in line:
            continue
        self_us, _, name = line[len("import time:"):].split("|")
        parts = name.strip().split(".")
        own[".".join(parts[:2]) if parts[0] == "humoto_cli" else parts[0]] += int(self_us) / 1e3
    return [("(all imports)", sum(own.values()))] + own.most_common(top)


def rounds(repeat: int, cwd: str, env: dict[str, str]) -> tuple[dict[str, list[float]], dict[str, list[float]]]:
    """Wall and CPU seconds of every command, ``repeat`` counted rounds after a warm-up, each
    round running the commands in turn (so that a busy machine slows them alike)."""
    walls: dict[str, list[float]] = {label: [] for label, _, _ in COMMANDS}
    cpus: dict[str, list[float]] = {label: [] for label, _, _ in COMMANDS}
    for round_ in range(repeat + 1):  # round 0: the warm-up
        for label, args, _ in COMMANDS:
            wall, cpu = run_once(args, cwd, env)
            if round_:
                walls[label].append(wall)
                cpus[label].append(cpu)
    return walls, cpus


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=9, help="counted rounds (default 9)")
    ap.add_argument("--importtime", action="store_true", help="also the import-time breakdown of each command")
    ap.add_argument("--top", type=int, default=12, help="packages shown per command with --importtime")
    opts = ap.parse_args()
    env = environment()
    cached = not (sys.flags.dont_write_bytecode or env.get("PYTHONDONTWRITEBYTECODE")) or \
        (ROOT / "humoto_cli" / "__pycache__").is_dir()
    print(f"python {sys.version.split()[0]} ({sys.executable}); hmt from {ROOT}; "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}; hmt's bytecode "
          f"{'cached' if cached else 'compiled from source at every run (PYTHONDONTWRITEBYTECODE, no __pycache__)'}")
    with tempfile.TemporaryDirectory() as cwd:
        walls, cpus = rounds(opts.repeat, cwd, env)
        base_wall, base_cpu = (statistics.median(v[COMMANDS[0][0]]) for v in (walls, cpus))
        print(f"\n{opts.repeat} rounds, each command in turn; seconds")
        print(f"{'command':<44} {'wall min':>8} {'median':>8} {'- base':>8}   {'cpu min':>8} {'median':>8} {'- base':>8}   target")
        for label, _, target in COMMANDS:
            w, c = walls[label], cpus[label]
            mw, mc = statistics.median(w), statistics.median(c)
            verdict = "" if target is None else f"<= {target:g} s wall: {'met' if mw <= target else 'NOT met'}"
            print(f"{label:<44} {min(w):8.3f} {mw:8.3f} {mw - base_wall:8.3f}   {min(c):8.3f} {mc:8.3f} {mc - base_cpu:8.3f}   {verdict}")
        if opts.importtime:
            for label, args, _ in COMMANDS:
                rows = importtime(args, cwd, env, opts.top)
                print(f"\n{label}: import time by package (own time, ms; one run under -X importtime, which slows it)")
                print("  " + ", ".join(f"{name} {ms:.1f}" for name, ms in rows))


if __name__ == "__main__":
    main()
