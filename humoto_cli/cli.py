"""The ``hmt`` command line: thin, parse -> call the library -> print -> exit code.

Results go to stdout, diagnostics and progress to stderr.  Exit codes: see
:class:`humoto_cli.errors.ExitCode` (design.md).
"""

import gc
import json
import os
import sys
import time
import warnings
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Optional

import typer
from typer.core import TyperArgument, TyperCommand, TyperGroup

from . import signals
from ._version import __version__
from .errors import ExitCode, SettingError, SpecError
from .outputs import OutputRefused, check_output
from .paths import resolve_spec, schemas_dir, shipped_specs, spec_title


class _PlainHelp:
    """Help without typer's Python types (``<bool>``, ``<str>``, ``<list[str]>``): an
    option shows its metavar (a flag nothing), an argument its name, and the usage line
    ``SPEC`` / ``RUNS...``."""

    def get_params(self, ctx):
        params = super().get_params(ctx)
        for p in params:
            argument = isinstance(p, TyperArgument)
            shown = None if argument or p.is_flag else p.metavar
            p.display_type_rich = lambda ctx, shown=shown: shown
            if argument:
                p.get_usage_pieces = lambda ctx, p=p: [p.display_name_raw + ("..." if p.nargs != 1 else "")]
        return params

    def get_short_help_str(self, limit: int = 45) -> str:
        """A command's line in ``hmt --help``: the first sentence of its help, whole (click
        would cut it to fit the terminal's width and end it with "...")."""
        return super().get_short_help_str(limit=10_000)


class _Command(_PlainHelp, TyperCommand):
    def invoke(self, ctx):
        _command_starts()
        return super().invoke(ctx)


class _Group(_PlainHelp, TyperGroup):
    pass


app = typer.Typer(
    name="hmt",
    cls=_Group,
    help="Hierarchical least-squares control of robots (the successor of Humoto).",
    no_args_is_help=True,
    add_completion=True,
    pretty_exceptions_show_locals=False,
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _fail(code: ExitCode, message: str) -> typer.Exit:
    """Print ``message`` on stderr, unwrapped (one diagnostic = one line), and exit."""
    typer.echo(message, err=True)
    return typer.Exit(int(code))


def _invalid(exc: SpecError) -> typer.Exit:
    """Exit 1 with the located diagnostics of ``exc``, one a line."""
    return _fail(ExitCode.INVALID_INPUT, "\n".join(str(d) for d in exc.diagnostics))


def _solver_overrides(prefix: str, **options) -> list[str]:
    """Solver options given on the command line as ``--set`` overrides of ``prefix solver.*``."""
    return [f"{prefix}solver.{key}={value}" for key, value in options.items() if value is not None]


def _positive_seconds(value: float | None) -> float | None:
    """``--time-limit`` as ``solver.time_limit`` in a file: greater than 0."""
    if value is not None and not value > 0:
        raise typer.BadParameter("must be greater than 0 seconds (as solver.time_limit in a spec)")
    return value


def _complete_spec(incomplete: str) -> list[str]:
    """Shell completion: the shipped specs whose name starts with ``incomplete``."""
    return [name for name, _ in shipped_specs() if name.startswith(incomplete)]


def _checked_output(path: Path | None, inputs=()) -> None:
    """Refuse (exit 1) an output that would destroy an input or a file that is not a regular one."""
    if path is not None:
        try:
            check_output(path, inputs)
        except OutputRefused as exc:
            raise _fail(ExitCode.INVALID_INPUT, str(exc)) from None


def _version(value: bool) -> None:
    if value:
        typer.echo(f"hmt {__version__}")
        raise typer.Exit()


@app.callback()
def main(
    version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True, help="Show the version.")] = False,
) -> None:
    """hmt: describe variables, tasks and priorities in YAML; solve them exactly."""


@app.command(cls=_Command)
def solve(
    spec: Annotated[str, typer.Argument(metavar="SPEC", autocompletion=_complete_spec, help="A spec file, or a shipped spec by name (see `hmt list`).")],
    json_out: Annotated[bool, typer.Option("--json", help="Print the solution as JSON.")] = False,
    method: Annotated[Optional[str], typer.Option(metavar="METHOD", help="lexicographic (default) or qp.")] = None,
    backend: Annotated[Optional[str], typer.Option(metavar="NAME", help="daqp, proxsuite, piqp, quadprog, clarabel, cvxpy[:SOLVER] or qpsolvers:SOLVER.")] = None,
    set_: Annotated[Optional[list[str]], typer.Option("--set", metavar="KEY=VALUE", help="Override a spec value: dotted.key=value (repeatable).")] = None,
    max_iterations: Annotated[Optional[int], typer.Option(min=1, metavar="N", help="Iteration limit per backend call.")] = None,
    time_limit: Annotated[Optional[float], typer.Option(metavar="SECONDS", callback=_positive_seconds, help="Time limit of the whole solve, seconds (> 0).")] = None,
) -> None:
    """Solve a `kind: problem` spec and print levels, violations and status."""
    path = resolve_spec(spec)
    if path is None:
        raise _fail(ExitCode.INVALID_INPUT, f"{spec}: no such file or shipped spec (see `hmt list`)")
    overrides = list(set_ or []) + _solver_overrides("", method=method, backend=backend,
                                                     max_iterations=max_iterations, time_limit=time_limit)
    try:
        with _loading():
            from .solvers import Solver
            from .spec import load_problem

            problem, hierarchy = load_problem(path, overrides)
        try:
            solver = Solver(problem.solver.method, problem.solver.backend, options=problem.solver.options)
        except ImportError as exc:
            hints = {"quadprog": " (GPL: install it with `pip install 'humoto-cli[quadprog]'`)",
                     "qpsolvers": " (LGPL: install it with `pip install 'humoto-cli[qpsolvers]'`)"}
            hint = hints.get(problem.solver.backend.partition(":")[0], "")
            raise _fail(ExitCode.INVALID_INPUT, f"backend '{problem.solver.backend}' is not installed{hint}: {exc}") from None
        solution = solver.solve(hierarchy, max_iterations=problem.solver.max_iterations,
                                time_limit=problem.solver.time_limit)
    except SpecError as exc:
        raise _invalid(exc) from None
    except KeyboardInterrupt:
        raise _fail(ExitCode.INTERRUPTED, "interrupted") from None
    if json_out:
        typer.echo(json.dumps(solution.to_json()))
    else:
        _print_solution(solution, problem.name or path.stem)
    for warning in solution.warnings:
        typer.echo(f"warning: {warning}", err=True)
    if not solution.certified:
        typer.echo(f"not solved: status {solution.status.value}: {solution.uncertified_reason}", err=True)
        raise typer.Exit(int(ExitCode.NOT_SOLVED))


def _print_solution(solution, title: str) -> None:
    from rich.console import Console
    from rich.table import Table

    out = Console(highlight=False)
    table = Table(title=f"{title}: {solution.status.value}", title_justify="left")
    for col in ("level", "task", "weight", "‖v‖", "level objective"):
        table.add_column(col, justify="left" if col == "task" else "right")
    for i, level in enumerate(solution.levels, start=1):
        for j, (name, t) in enumerate(level.tasks.items()):
            table.add_row(str(i) if j == 0 else "", name, f"{t.weight:g}", f"{t.norm:.6g}",
                          f"{level.objective:.6g}" if j == 0 else "")
    out.print(table)
    for name, value in solution.variables.items():
        out.print(f"{name} = [{', '.join(f'{v:.6g}' for v in value)}]")
    out.print(f"method {solution.method}, backend {solution.backend}, {solution.iterations} iterations, "
              f"{solution.time_s * 1e3:.3f} ms (backend {solution.backend_time_s * 1e3:.3f} ms)")
    if solution.message:
        out.print(solution.message, markup=False)


@app.command(cls=_Command)
def simulate(
    scenario: Annotated[str, typer.Argument(metavar="SCENARIO", autocompletion=_complete_spec, help="A scenario file, or a shipped scenario by name (wpg04/walk_forward).")],
    output: Annotated[Optional[Path], typer.Option("-o", "--output", metavar="RUN.mcap", help="Write the MCAP log here (atomically; never onto an input or a file that is not a regular one).")] = None,
    json_out: Annotated[bool, typer.Option("--json", help="Print the summary as JSON.")] = False,
    method: Annotated[Optional[str], typer.Option(metavar="METHOD", help="lexicographic or qp (default: the controller's).")] = None,
    backend: Annotated[Optional[str], typer.Option(metavar="NAME", help="daqp, proxsuite, piqp, quadprog or clarabel.")] = None,
    set_: Annotated[Optional[list[str]], typer.Option("--set", metavar="KEY=VALUE", help="Override a value: key=value (scenario), controller.key=value, robot.key=value.")] = None,
) -> None:
    """Run a scenario in closed loop; log every control step to MCAP; print a summary."""
    path = resolve_spec(scenario)
    if path is None:
        raise _fail(ExitCode.INVALID_INPUT, f"{scenario}: no such file or shipped scenario (see `hmt list`)")
    _checked_output(output)
    overrides = list(set_ or []) + _solver_overrides("controller.", method=method, backend=backend)
    try:
        _blas_starts_as_the_loop_runs_it()
        with _loading():
            from .families import load_scenario
            from .sim.run import simulate as run_scenario

            loaded = load_scenario(path, overrides)
        _checked_output(output, [path, *loaded.files.values()])
        with _progress() as on_step:
            result = run_scenario(loaded, output, on_step=on_step)
    except SpecError as exc:
        raise _invalid(exc) from None
    except SettingError as exc:
        raise _fail(ExitCode.USAGE, str(exc)) from None
    except ImportError as exc:
        raise _fail(ExitCode.INVALID_INPUT, f"backend not installed: {exc}") from None
    except KeyboardInterrupt:
        raise _fail(ExitCode.INTERRUPTED, "interrupted: no log written") from None
    except OSError as exc:
        raise _fail(ExitCode.INVALID_INPUT, f"cannot write {output}: {exc.strerror}") from None
    summary = result.summary(loaded.name)
    if result.warned_steps:
        typer.echo(f"warning: {result.warned_steps} of {result.steps} steps were solved with warnings; the first: "
                   + "; ".join(result.warnings), err=True)
    if json_out:
        typer.echo(json.dumps(summary))
    else:
        t = summary["timing"]
        final = summary["final"] or {}
        typer.echo(f"{summary['scenario']}: {summary['status']}, {summary['steps']} steps, "
                   f"t = {final.get('t', 0.0):g} s; step median {t['step_median_s'] * 1e3:.3f} ms "
                   f"(max {t['step_max_s'] * 1e3:.3f} ms), solve median {t['solve_median_s'] * 1e3:.3f} ms; {summary['outcome']}")
        if final:
            typer.echo(loaded.family.final_line(final))
        if result.output is not None:
            typer.echo(f"wrote {result.output}")
    if summary["outcome"] != "completed":
        if result.message:
            typer.echo(f"{summary['outcome']}: {result.message}", err=True)
        raise typer.Exit(int(ExitCode.NOT_SOLVED))


@app.command(cls=_Command)
def analyze(
    spec: Annotated[str, typer.Argument(metavar="SPEC", autocompletion=_complete_spec, help="A scenario whose family has model variants (pepper/circle_fast), or such a controller (kind: mpc), run on the family's analysis scenario.")],
    versions: Annotated[Optional[str], typer.Option(metavar="V,V,...", help="Comma-separated model variants (default: all of the family's).")] = None,
    reference: Annotated[Optional[str], typer.Option(metavar="V", help="The variant whose trajectory the others are compared with (default: the family's).")] = None,
    json_out: Annotated[bool, typer.Option("--json", help="Print the report as JSON.")] = False,
    set_: Annotated[Optional[list[str]], typer.Option("--set", metavar="KEY=VALUE", help="Override a value, as for simulate.")] = None,
) -> None:
    """Condition numbers and agreement of a family's model variants (Pepper's versions) over a closed-loop run.

    For each variant: the condition numbers of the problems it produces (objective Hessian,
    constraint matrix) and how far its trajectory gets from the reference variant's."""
    from .families import with_variants
    from .sim.conditioning import analyze as run_analysis

    path = resolve_spec(spec)
    if path is None:
        raise _fail(ExitCode.INVALID_INPUT, f"{spec}: no such file or shipped spec (see `hmt list`)")
    try:
        fam, path, overrides = with_variants(path, list(set_ or []))
        _, known, default = fam.variants
        reference = reference or default
        chosen = [v.strip() for v in versions.split(",") if v.strip()] if versions else list(known)
        bad = [v for v in chosen + [reference] if v not in known]
        if bad or not chosen:
            raise _fail(ExitCode.INVALID_INPUT, f"--versions/--reference: unknown version '{bad[0] if bad else versions}' (versions: {', '.join(known)})")
        with _spinner(f"analyzing {len(set(chosen) | {reference})} model versions"):
            reports = run_analysis(path, chosen, reference, overrides)
    except SpecError as exc:
        raise _invalid(exc) from None
    except SettingError as exc:
        raise _fail(ExitCode.USAGE, str(exc)) from None
    except KeyboardInterrupt:
        raise _fail(ExitCode.INTERRUPTED, "interrupted") from None
    if json_out:
        typer.echo(json.dumps({"scenario": str(path), "reference": reference, "versions": [r.to_json() for r in reports]}))
        return
    from rich import box
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"{path.stem}: condition numbers over the run's steps (κ(H) of the objective Hessian, "
                        f"κ(A) of the constraints); largest distance from {reference}'s trajectory",
                  title_justify="left", box=box.SIMPLE_HEAD, show_edge=False, collapse_padding=True, pad_edge=False)
    for col in ("version", "status", "steps", "κ(H)\nmedian", "κ(H)\nmax", "κ(A)\nmedian", "κ(A)\nmax", "distance\n(m)", "solve\n(ms)"):
        table.add_column(col, justify="left" if col in ("version", "status") else "right", no_wrap=True)
    for r in reports:
        j = r.to_json()
        h, c = j["hessian_condition"], j["constraint_condition"]
        table.add_row(r.version, r.status, str(r.steps), f"{h['median']:.1e}", f"{h['max']:.1e}", f"{c['median']:.1e}",
                      f"{c['max']:.1e}", "-" if r.deviation is None else f"{r.deviation:.0e}", f"{(j['solve_median_s'] or 0) * 1e3:.2f}")
    Console(highlight=False).print(table)


def _load_runs(paths: list[Path]):
    """The runs logged in ``paths`` (exit 1 on anything else); where a log is cut off, a
    warning on stderr says where."""
    from .log.reader import TruncatedLog
    from .view.runs import LogError, load_run

    runs, error = [], None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", TruncatedLog)
        try:
            runs = [load_run(p) for p in paths]
        except LogError as exc:
            error = exc
    for w in caught:
        if issubclass(w.category, TruncatedLog):
            typer.echo(f"warning: {w.message}", err=True)
        else:
            warnings.showwarning(w.message, w.category, w.filename, w.lineno)
    if error is not None:
        raise _fail(ExitCode.INVALID_INPUT, str(error))
    if len({r.family for r in runs}) > 1:
        raise _fail(ExitCode.INVALID_INPUT, f"runs of different model families cannot be overlaid ({', '.join(sorted({r.family for r in runs}))})")
    return runs


@app.command(cls=_Command)
def view(
    runs: Annotated[list[Path], typer.Argument(metavar="RUNS", help="One or more MCAP logs of `hmt simulate` (overlaid in distinct colours).")],
    port: Annotated[int, typer.Option(min=0, max=65535, metavar="PORT", help="Port (0: any free one; a busy port moves to the next free one).")] = 8080,
    host: Annotated[str, typer.Option(metavar="ADDRESS", help="Address to bind (loopback by default; the viewer has no authentication).")] = "127.0.0.1",
    html: Annotated[Optional[Path], typer.Option("--html", metavar="FILE", help="Write one self-contained HTML file that plays back offline, and exit.")] = None,
    screenshot: Annotated[Optional[Path], typer.Option("--screenshot", metavar="PNG", help="Take a PNG of the viewer in headless Chromium, and exit.")] = None,
    step: Annotated[int, typer.Option(min=0, metavar="K", help="The control step shown first.")] = 0,
) -> None:
    """Play runs back in the browser (viser): feet, support, CoM, CoP and the plan, or
    Pepper's base, body and wheels; timeline, play/pause, speed and plots."""
    for output in (html, screenshot):
        _checked_output(output, runs)
    loaded = _load_runs(runs)
    if html is not None:
        from .view.app import export_html

        try:
            export_html(loaded, html)
        except OSError as exc:
            raise _fail(ExitCode.INVALID_INPUT, f"cannot write {html}: {exc.strerror}") from None
        typer.echo(f"wrote {html}")
        return
    from .view.app import Viewer, check_host

    try:
        exposed = check_host(host)
    except ValueError as exc:
        raise _fail(ExitCode.INVALID_INPUT, str(exc)) from None
    if exposed:
        typer.echo(f"warning: --host {host} listens beyond this machine; the viewer has no authentication: "
                   f"anyone who reaches the port can watch the runs and drive the playback", err=True)
    viewer = Viewer(loaded, host=host, port=port)
    try:
        viewer.show(step)
        if screenshot is not None:
            from .view.browser import screenshot_viewer

            try:
                screenshot_viewer(viewer.url, screenshot, "step")
            except RuntimeError as exc:
                raise _fail(ExitCode.INVALID_INPUT, str(exc)) from None
            typer.echo(f"wrote {screenshot}")
            return
        typer.echo(f"hmt view: {viewer.url} (Ctrl-C stops)")
        sys.stdout.flush()
        while True:
            time.sleep(3600)
    except KeyboardInterrupt as exc:
        raise _fail(ExitCode.INTERRUPTED, "stopped") from exc
    finally:
        viewer.stop()


@app.command(cls=_Command)
def plot(
    runs: Annotated[list[Path], typer.Argument(metavar="RUNS", help="One or more MCAP logs of `hmt simulate` (overlaid), or the Parquet table of `hmt sweep`.")],
    output: Annotated[Path, typer.Option("-o", "--output", metavar="FIGURE", help="The figure: .png, .pdf or .svg (never onto an input or a file that is not a regular one).")],
    metric: Annotated[str, typer.Option(metavar="METRIC", help="A sweep table: the metric shown, or outcome (the success rate).")] = "outcome",
    x: Annotated[Optional[str], typer.Option(metavar="KEY", help="A sweep table: the parameter on the x axis (default: the first).")] = None,
    y: Annotated[Optional[str], typer.Option(metavar="KEY", help="A sweep table: a parameter on the y axis (a heat map; default: the second).")] = None,
    lines: Annotated[Optional[str], typer.Option(metavar="KEY", help="A sweep table: one line per value of this parameter (instead of a heat map).")] = None,
    facet: Annotated[Optional[str], typer.Option(metavar="KEY", help="A sweep table: one panel per value of this parameter.")] = None,
) -> None:
    """Static figures: the plane (CoM, CoP, feet / base, body) and x / y over time with the
    support bounds (Pepper: CoP relative to the base, and the wheel speeds); of a sweep's
    table: a metric or the success rate over one parameter (lines) or two (a heat map)."""
    from .view.plot import write_figure

    if output.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise _fail(ExitCode.INVALID_INPUT, f"{output}: the figure must be .png, .pdf or .svg")
    _checked_output(output, runs)
    if any(p.suffix.lower() == ".parquet" for p in runs):
        _plot_study(runs, output, metric=metric, x=x, y=y, lines=lines, facet=facet)
        return
    loaded = _load_runs(runs)
    try:
        write_figure(loaded, output)
    except OSError as exc:
        raise _fail(ExitCode.INVALID_INPUT, f"cannot write {output}: {exc.strerror}") from None
    typer.echo(f"wrote {output}")


@app.command(cls=_Command)
def sweep(
    spec: Annotated[str, typer.Argument(metavar="SPEC", autocompletion=_complete_spec, help="A kind: sweep spec, or a shipped one by name (sweeps/push_recovery).")],
    output: Annotated[Optional[Path], typer.Option("-o", "--output", metavar="TABLE", help="The Parquet table (default: the spec's output, else NAME.parquet).")] = None,
    workers: Annotated[Optional[int], typer.Option(min=1, metavar="N", help="Worker processes of the local Dask cluster (default: the cores).")] = None,
    scheduler: Annotated[Optional[str], typer.Option(metavar="ADDRESS", help="Run on an existing Dask scheduler instead (tcp://host:8786).")] = None,
    resume: Annotated[bool, typer.Option("--resume", help="Skip the runs already in the table.")] = False,
    json_out: Annotated[bool, typer.Option("--json", help="Print the summary as JSON.")] = False,
) -> None:
    """Run every combination of a sweep's parameters (and Monte-Carlo samples) on Dask; one
    row per run in a Parquet table (outcome, metrics, seed, wall time)."""
    from .sweep.driver import SweepError, run_sweep

    path = resolve_spec(spec)
    if path is None:
        raise _fail(ExitCode.INVALID_INPUT, f"{spec}: no such file or shipped sweep (see `hmt list`)")
    try:
        result = run_sweep(path, output, workers=workers, scheduler=scheduler, resume=resume)
    except SpecError as exc:
        raise _invalid(exc) from None
    except SweepError as exc:
        raise _fail(ExitCode.INVALID_INPUT, str(exc)) from None
    except KeyboardInterrupt as exc:
        raise _fail(ExitCode.INTERRUPTED, f"interrupted: {exc.args[0] if exc.args else 'no table written'}") from None
    if json_out:
        typer.echo(json.dumps(result.to_json()))
    else:
        counts = ", ".join(f"{n} {o}" for o, n in result.outcomes.items())
        typer.echo(f"ran {result.ran} of {result.total} runs in {result.wall_s:.1f} s ({result.skipped} already in the table); "
                   f"the table: {counts}")
        typer.echo(f"wrote {result.output}")


def _plot_study(tables: list[Path], output: Path, **choice) -> None:
    from .sweep.plot import Choice
    from .sweep.table import SweepError
    from .view.plot import write_study_figure

    if len(tables) != 1:
        raise _fail(ExitCode.INVALID_INPUT, "a sweep's table is plotted alone (one .parquet file)")
    try:
        write_study_figure(tables[0], output, Choice(**choice))
    except SweepError as exc:
        raise _fail(ExitCode.INVALID_INPUT, str(exc)) from None
    except OSError as exc:
        raise _fail(ExitCode.INVALID_INPUT, f"cannot write {output}: {exc.strerror}") from None
    typer.echo(f"wrote {output}")


# The cyclic garbage collector at start-up and exit: importing typer, pydantic and numpy and
# loading a spec make some 10^5 objects that live as long as the process and free few, and
# every collection meanwhile scans them again (30-50 ms of a simulate's start-up), the last one
# at exit too (~60 ms).  So the console script (run) parses its command line with the
# collector paused, a command imports and loads what it runs with it paused (_loading), what
# was made by then is frozen (later collections scan only the objects made after it; the
# loop unfreezes them when it ends), and the process is frozen whole before it exits.  Called
# in-process (tests, typer's CliRunner), the commands leave the collector as it is.
_console = False  # run() runs: the process is the console script's, its command the only one
_managed_gc = False  # run() paused the collector and resumes it when a command starts


def _command_starts() -> None:
    """The command line is parsed: freeze what that made, resume collecting."""
    if _managed_gc:
        gc.freeze()
        gc.enable()


@contextmanager
def _loading():
    """The collector paused while a command imports and loads what it runs, and what that
    made frozen after (run by the console script; in-process, nothing)."""
    if not _managed_gc:
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        gc.freeze()
        gc.enable()


def _blas_starts_as_the_loop_runs_it() -> None:
    """numpy's OpenBLAS starts a thread per core when it is imported, and they spin a while
    (~40 ms of CPU on 2 cores, taken from the command on a busy machine) before the loop limits
    BLAS to its one thread: where the loop will (``HMT_BLAS_THREADS`` unset or 1) and no BLAS or
    OpenMP variable says otherwise, the console script has BLAS start with one."""
    from .blas import blas_threads_setting

    if (_console and "numpy" not in sys.modules and blas_threads_setting() == 1
            and not any(v in os.environ for v in ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS"))):
        os.environ["OPENBLAS_NUM_THREADS"] = "1"


@contextmanager
def _progress():
    """A one-line progress display on stderr when it is a terminal (nothing otherwise)."""
    if not sys.stderr.isatty():
        yield None
        return
    from rich.console import Console

    console = Console(stderr=True)
    with console.status("simulating") as status:
        def update(rec) -> None:
            if rec.step % 10 == 0:
                status.update(f"simulating: t = {rec.t:.1f} s, step {rec.step}")
        yield update


@contextmanager
def _spinner(what: str):
    """A spinner with the elapsed time on stderr when it is a terminal (nothing otherwise)."""
    if not sys.stderr.isatty():
        yield
        return
    from rich.console import Console
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    with Progress(SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn(),
                  console=Console(stderr=True), transient=True) as progress:
        progress.add_task(what, total=None)
        yield


@app.command("list", cls=_Command)
def list_specs() -> None:
    """List the shipped specs and scenarios (name, kind, title) and the installed backends."""
    from rich.console import Console
    from rich.table import Table

    from .solvers import available_backends
    from .spec.yaml_loader import load_file

    table = Table(show_header=True, header_style="bold")
    for col in ("name", "kind", "title"):
        table.add_column(col, overflow="fold")
    for name, path in shipped_specs():
        try:
            data = load_file(path).data
            kind, title = data.get("kind", "?"), spec_title(path.read_text(encoding="utf-8"), data)
        except SpecError:
            kind, title = "invalid", ""
        table.add_row(name, str(kind), title)
    out = Console(highlight=False)
    out.print(table)
    out.print(f"backends installed: {', '.join(available_backends())}")


@app.command(cls=_Command)
def schema(
    check: Annotated[bool, typer.Option("--check", help="Exit 4 if the schemas in DIR are stale; write nothing.")] = False,
    out_dir: Annotated[Optional[Path], typer.Option("--dir", metavar="DIR", help="Directory of the schemas (default: write into ./schemas; check the shipped ones).")] = None,
) -> None:
    """Write the JSON Schemas of the spec kinds (or check that they are up to date)."""
    from .schemas import stale_schemas, write_schemas

    if check:
        directory = out_dir or schemas_dir()
        stale = stale_schemas(directory)
        if stale:
            raise _fail(ExitCode.SCHEMA_STALE, f"stale schemas in {directory}: {', '.join(stale)} (run `hmt schema`)")
        typer.echo(f"schemas in {directory} are up to date")
        return
    for path in write_schemas(out_dir or Path("schemas")):
        typer.echo(f"wrote {path}")


def run(collector_paused: bool = False) -> None:
    """The console script: SIGTERM and SIGHUP stop a command like Ctrl-C does (outputs
    removed), and the exit code is the shell's 128 + signal number.  ``collector_paused``:
    the caller paused the garbage collector, for this to resume it (see above)."""
    global _console, _managed_gc
    signals.install()
    _console = True
    _managed_gc = collector_paused or gc.isenabled()
    if _managed_gc:
        gc.disable()
    try:
        app(prog_name="hmt")
    except KeyboardInterrupt as exc:  # while typer builds the command line, before it handles them
        raise SystemExit(signals.exit_code(exc)) from None
    except SystemExit:
        if signals.received is not None:
            raise SystemExit(signals.exit_code()) from None
        raise
    except Exception:
        # a library that wraps the exceptions of the Python code it calls (pydantic-core
        # building a model's validator while a command imports) turns the Interrupted of a
        # signal into its own error: after a handled signal, any error is the interruption
        if signals.received is not None:
            typer.echo("interrupted", err=True)
            raise SystemExit(signals.exit_code()) from None
        raise
    finally:
        gc.freeze()  # the process ends: its last collections need not scan all it made
