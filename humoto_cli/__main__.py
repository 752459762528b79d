"""The ``hmt`` console script (and ``python -m humoto_cli``): the signal handlers first, then
the command line, so that a signal while it is being imported exits quietly too.

``hmt --version`` alone is answered here, before the command line is imported: it needs
none of typer (and typer's parsing of any option imports pydantic).  Every other command
line goes to :mod:`humoto_cli.cli`, whose commands import what they use when they run."""

import gc
import sys

from . import signals

signals.install()  # as the console script's module is loaded: before anything else is imported


def main() -> None:
    if sys.argv[1:] == ["--version"]:  # what `hmt --version` prints through typer, without it
        from ._version import __version__

        print(f"hmt {__version__}")
        return
    collecting = gc.isenabled()
    gc.disable()  # while typer is imported too: the command line resumes it (humoto_cli.cli)
    try:
        from .cli import run

        run(collector_paused=collecting)
    except KeyboardInterrupt as exc:  # (a signal before run's own handling begins)
        sys.exit(signals.exit_code(exc))


if __name__ == "__main__":
    main()
