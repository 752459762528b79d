"""Where the shipped specs and schemas are: ``$HMT_HOME``, the copy inside an installed
wheel (``humoto_cli/_data``), or the source checkout the package runs from; and how a
shipped spec is named (its path under ``specs/``, with or without ``.yaml``)."""

from __future__ import annotations

import os
import re
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent
_SENTENCE_END = re.compile(r"(?<!\be\.g)(?<!\bi\.e)\.(?=\s|$)")
TITLE_LENGTH = 120  # characters of a title in `hmt list`


def data_root() -> Path:
    for root in (os.environ.get("HMT_HOME"), _PACKAGE / "_data", _PACKAGE.parent):
        if root and (Path(root) / "specs").is_dir():
            return Path(root)
    return _PACKAGE.parent


def specs_dir() -> Path:
    return data_root() / "specs"


def schemas_dir() -> Path:
    return data_root() / "schemas"


def shipped_spec(name: str) -> Path | None:
    """The shipped spec ``name`` (``robots/hrp2`` or ``robots/hrp2.yaml``), or None."""
    root = specs_dir().resolve()
    path = (root / (name if name.endswith(".yaml") else f"{name}.yaml")).resolve()
    return path if path.is_file() and root in path.parents else None


def resolve_spec(name: str) -> Path | None:
    """A file path as given, or a shipped spec by name (:func:`shipped_spec`)."""
    p = Path(name)
    return p if p.is_file() else shipped_spec(name)


def shipped_specs() -> list[tuple[str, Path]]:
    root = specs_dir()
    return sorted((str(p.relative_to(root).with_suffix("")), p) for p in root.rglob("*.yaml"))


def shipped_like(name: str) -> list[str]:
    """The shipped specs whose path ends like ``name`` (``../robots/hrp2.yaml`` ->
    ``robots/hrp2``; ``controller.yaml`` -> every shipped ``controller``)."""
    parts = [p for p in Path(name).with_suffix("").parts if p not in ("..", ".")]
    n = len(parts)
    return [shipped for shipped, _ in shipped_specs() if n and Path(shipped).parts[-n:] == tuple(parts)]


def spec_title(text: str, data: object) -> str:
    """A spec's title: its ``title:`` field, else the first sentence of the comment it
    begins with (editor modelines skipped), at most :data:`TITLE_LENGTH` characters."""
    if isinstance(data, dict) and isinstance(data.get("title"), str):
        return data["title"]
    lines = []
    for line in text.splitlines():
        if not line.startswith("#"):
            break
        comment = line.lstrip("#").strip()
        if not comment.startswith("yaml-language-server:"):
            lines.append(comment)
    words = " ".join(lines)
    end = _SENTENCE_END.search(words)
    title = words[: end.start()] if end else words
    return title if len(title) <= TITLE_LENGTH else title[: TITLE_LENGTH - 1].rsplit(" ", 1)[0] + "…"
