"""``--set dotted.key=value`` overrides, applied to a document before validation.

The value is read as YAML (so ``--set solver.time_limit=1e-3`` is a float and
``--set tasks.box.bounds.upper=[1, 2]`` a list); list elements are addressed by their
index (``hierarchy.1.0.weight=2``, ``-1`` the last).  An override's errors name the override
itself, which has no lines: ``--set solver.backend=foo: solver.backend: ...``.
"""

from __future__ import annotations

from ..errors import Diagnostic, SpecError
from .yaml_loader import Document, Mark, load_text


def parse_override(text: str) -> tuple[str, object, Mark]:
    """``dotted.key=value`` -> the key, the value read as YAML, and the mark of the override."""
    here = Mark(f"--set {text}", 0, 0)
    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise SpecError([Diagnostic(here, "", "expected dotted.key=value")])
    key = key.strip()
    return key, (_value(key, raw, here) if raw.strip() else None), here


def _value(key: str, raw: str, here: Mark):
    """``raw`` read as YAML; its errors point at the override and at their path below ``key``."""
    try:
        return load_text(raw, here.source).data
    except SpecError as exc:
        raise SpecError([Diagnostic(here, key + (d.path if d.path.startswith("[") or not d.path else "." + d.path),
                                    f"the value: {d.message}") for d in exc.diagnostics]) from None


def apply_overrides(doc: Document, overrides: list[str]) -> Document:
    for text in overrides:
        set_value(doc, *parse_override(text))
    return doc


def set_value(doc: Document, key: str, value, here: Mark) -> None:
    """Set the dotted ``key`` of ``doc`` to ``value``; errors about it will point at ``here``."""
    parts = [int(p) if p.lstrip("-").isdigit() else p for p in key.split(".")]
    node = doc.data
    for depth, part in enumerate(parts[:-1]):
        parts[depth] = part = _index(node, part)
        node = _child(node, part, parts[: depth + 1], here, create=True)
    last = parts[-1] = _index(node, parts[-1])
    if isinstance(node, list):
        if not isinstance(last, int) or not 0 <= last < len(node):
            raise SpecError([Diagnostic(here, key, f"no element {parts[-1]} in a list of {len(node)}")])
    elif not isinstance(node, dict):
        raise SpecError([Diagnostic(here, key, "cannot set a key inside a plain value")])
    node[last] = value
    path = tuple(parts)
    # everything at or below the overridden path now comes from the override
    for marks in (doc.key_marks, doc.value_marks):
        for p in [p for p in marks if p[: len(path)] == path]:
            del marks[p]
        marks[path] = here


def _index(node, part):
    """A negative index of a list as the index the document's marks use (``-1``: the last)."""
    if isinstance(node, list) and isinstance(part, int) and -len(node) <= part < 0:
        return part + len(node)
    return part


def _child(node, part, path, here: Mark, create: bool):
    if isinstance(node, dict):
        if part not in node and create:
            node[part] = {}
        return node[part]
    if isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
        return node[part]
    raise SpecError([Diagnostic(here, ".".join(map(str, path)), "no such key or index in the document")])
