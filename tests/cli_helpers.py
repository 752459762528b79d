"""Running the ``hmt`` app in-process and writing spec files for tests."""

from pathlib import Path

from typer.testing import CliRunner

from humoto_cli.cli import app

VALID = """\
kind: problem
name: example
variables:
  x: 3
  y: 2
tasks:
  box:
    bounds:
      variable: x
      indices: [0, 2]
      lower: [-1, -1]
      upper: 1.0
  track:
    terms: {x: [[1, 0, 0], [0, 1, 0]]}
    equals: [0.5, 2.0]
  limit:
    terms:
      x: [[1, 1, 1]]
      y: [[1, 0]]
    upper: [1.0]
  small:
    terms: {y: [[1, 0], [0, 1]]}
    equals: 0
hierarchy:
  - [box, limit]
  - [{task: track, weight: 10.0}, small]
"""


def hmt(*args: str):
    return CliRunner().invoke(app, list(args))


def write(tmp_path: Path, text: str, name: str = "spec.yaml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p
