"""Where the shipped specs and schemas are: ``$HMT_HOME``, the copy inside an installed
wheel (``humoto_cli/_data``), or the source checkout the package runs from."""

from __future__ import annotations

import os
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def data_root() -> Path:
    for root in (os.environ.get("HMT_HOME"), _PACKAGE / "_data", _PACKAGE.parent):
        if root and (Path(root) / "specs").is_dir():
            return Path(root)
    return _PACKAGE.parent


def specs_dir() -> Path:
    return data_root() / "specs"


def schemas_dir() -> Path:
    return data_root() / "schemas"


def resolve_spec(name: str) -> Path | None:
    """A file path as given, or a shipped spec named by its path under ``specs/`` without
    ``.yaml`` (``problems/two_level``)."""
    p = Path(name)
    if p.is_file():
        return p
    shipped = specs_dir() / f"{name}.yaml"
    return shipped if shipped.is_file() else None


def shipped_specs() -> list[tuple[str, Path]]:
    root = specs_dir()
    return sorted((str(p.relative_to(root).with_suffix("")), p) for p in root.rglob("*.yaml"))
