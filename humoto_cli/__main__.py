"""The ``hmt`` console script (and ``python -m humoto_cli``): the signal handlers first, then
the command line, so that a signal while it is being imported exits quietly too."""

import sys

from . import signals

signals.install()  # as the console script's module is loaded: before anything else is imported


def main() -> None:
    try:
        from .cli import run
    except KeyboardInterrupt as exc:
        sys.exit(signals.exit_code(exc))
    run()


if __name__ == "__main__":
    main()
