"""What ``hmt sweep`` does: read the spec, expand it into its runs, check the first one,
open the Dask cluster and run the plan with a progress bar on a terminal (stderr)."""

from __future__ import annotations

import sys
from contextlib import contextmanager
from pathlib import Path

from ..outputs import OutputRefused, check_output
from ..paths import resolve_spec
from .plan import check_first, plan
from .runner import SweepResult, client, run_plan
from .spec import load_sweep
from .table import SweepError

__all__ = ["SweepError", "run_sweep"]


def output_path(spec_output: str | None, name: str, given: Path | None, inputs: list[Path]) -> Path:
    """``-o``, else the spec's ``output`` (relative to the current directory), else NAME.parquet;
    refused when it is one of the ``inputs`` or not a regular file (:mod:`humoto_cli.outputs`)."""
    path = given or Path(spec_output or f"{name}.parquet")
    if path.suffix.lower() != ".parquet":
        raise SweepError(f"{path}: the table must be a .parquet file")
    try:
        check_output(path, inputs)
    except OutputRefused as exc:
        raise SweepError(str(exc)) from None
    return path


@contextmanager
def _progress(total_hint: int):
    """A progress bar on stderr when it is a terminal: yields ``on_row(done, total)`` (or None)."""
    if not sys.stderr.isatty():
        yield None
        return
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

    with Progress("sweep", BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                  console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task("sweep", total=total_hint)

        def on_row(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total)
        yield on_row


def run_sweep(spec_path: Path, output: Path | None = None, workers: int | None = None, scheduler: str | None = None,
              resume: bool = False) -> SweepResult:
    """Run the sweep of ``spec_path`` (raises SpecError, SweepError; KeyboardInterrupt after
    writing the finished runs, its message says where)."""
    spec, doc = load_sweep(spec_path)
    the_plan = plan(spec, doc)
    scenario = resolve_spec(the_plan.source) or Path(the_plan.source)
    path = output_path(spec.output, the_plan.name, output, [spec_path, scenario])
    check_first(the_plan, doc)
    try:
        with client(workers, scheduler) as c, _progress(len(the_plan.runs)) as on_row:
            return run_plan(the_plan, path, c, resume, on_row)
    except KeyboardInterrupt:
        where = f"the finished runs are in {path} (--resume runs the others)" if path.is_file() else "no table written"
        raise KeyboardInterrupt(where) from None
