"""Opening and scrubbing a long log in the viewer (issue: a 10,000-step log opens in under
3 s and scrubs without lag).

Writes a 10,000-step log (``pepper/stand`` for 1000 s, or ``--log`` an existing one), then
measures in this run: reading and validating the log (``load_run``), starting the viewer
(scene, GUI, plots), the server-side update of one scrubbing move (``show(k)``, median and
max over 200 random steps), and in Debian's headless Chromium the time from loading the page
to the GUI, and from a slider move to the new step on screen (median of 10).
Usage: ``python benchmarks/bench_view.py [--log run.mcap] [--no-browser]``.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from humoto_cli.view.app import Viewer
from humoto_cli.view.runs import load_run


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--log", type=Path)
    ap.add_argument("--no-browser", action="store_true")
    args = ap.parse_args()
    log = args.log
    if log is None:
        log = Path(tempfile.mkdtemp()) / "long.mcap"
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "from humoto_cli.cli import run; run()", "simulate", "pepper/stand",
                        "--set", "motion.0.duration=1000", "-o", str(log)], check=True, capture_output=True)
        print(f"wrote a log in {time.perf_counter() - t0:.1f} s: {log} ({log.stat().st_size / 1e6:.1f} MB)")
    t0 = time.perf_counter()
    run = load_run(log)
    t_load = time.perf_counter() - t0
    t0 = time.perf_counter()
    viewer = Viewer([run], port=0)
    t_start = time.perf_counter() - t0
    rng = np.random.default_rng(0)
    moves = []
    for k in rng.integers(0, run.steps, 200):
        t0 = time.perf_counter()
        viewer.show(int(k))
        moves.append(time.perf_counter() - t0)
    print(f"{run.steps} steps: load {t_load:.2f} s, viewer start {t_start:.2f} s, open total {t_load + t_start:.2f} s; "
          f"show(k) median {1e3 * statistics.median(moves):.2f} ms, max {1e3 * max(moves):.2f} ms")
    if not args.no_browser:
        from humoto_cli.view.browser import dismiss_notifications, local_page

        viewer.show(0)
        with local_page() as (page, _):
            t0 = time.perf_counter()
            page.goto(viewer.url)
            page.get_by_text(f"of {run.steps - 1}").first.wait_for(timeout=60000)
            t_page = time.perf_counter() - t0
            dismiss_notifications(page)
            slider = page.get_by_role("slider").first
            slider.focus()
            lags = []
            for i in range(10):
                target = run.steps - 1 if i % 2 == 0 else 0
                t0 = time.perf_counter()
                slider.press("End" if target else "Home")
                page.get_by_text(f"step {target}", exact=True).first.wait_for(timeout=10000)
                lags.append(time.perf_counter() - t0)
        print(f"browser: page to GUI {t_page:.2f} s; slider move to the new step on screen median "
              f"{1e3 * statistics.median(lags):.0f} ms, max {1e3 * max(lags):.0f} ms")
    viewer.stop()


if __name__ == "__main__":
    main()
