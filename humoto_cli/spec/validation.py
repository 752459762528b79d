"""Turning pydantic's errors into located diagnostics.

pydantic reports locations such as ``('tasks', 'track', 'equals', 'list[float]', 2)``:
parts that are not in the document (union members, validator names) are dropped and the
rest is looked up in the document's marks.  Errors at one location from the members of a
union (``float | list[float]``) become one message: ``expected a number or a list of
numbers``.
"""

from __future__ import annotations

from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from ..errors import Diagnostic, SpecError
from .yaml_loader import Document

M = TypeVar("M", bound=BaseModel)

_MEMBER_NAMES = {"float": "a number", "list[float]": "a list of numbers", "int": "an integer",
                 "list[int]": "a list of integers", "str": "a name"}


def _document_path(data: Any, loc: tuple) -> tuple[tuple, list[str]]:
    """The parts of ``loc`` that exist in ``data``, and the union members skipped."""
    path, members, node = [], [], data
    for part in loc:
        if isinstance(node, dict) and part in node:
            node = node[part]
            path.append(part)
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            node = node[part]
            path.append(part)
        elif isinstance(part, str) and not (isinstance(node, dict)):
            members.append(part)
        elif isinstance(node, dict) and isinstance(part, str):
            path.append(part)  # a missing or unknown key: keep it for the message
            node = None
        else:
            members.append(str(part))
    return tuple(path), members


def validate(model: type[M], doc: Document, data: Any | None = None) -> M:
    """``model.model_validate`` with every error located in ``doc``."""
    data = doc.data if data is None else data
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise SpecError(diagnostics(exc, doc, data)) from None


def diagnostics(exc: ValidationError, doc: Document, data: Any) -> list[Diagnostic]:
    grouped: dict[tuple, list[tuple[dict, list[str]]]] = {}
    for err in exc.errors(include_url=False):
        path, members = _document_path(data, tuple(err["loc"]))
        grouped.setdefault(path, []).append((err, members))
    out = []
    for path, errs in grouped.items():
        err, members = errs[0]
        kind = err["type"]
        if kind == "missing":
            diag = doc.error(path[:-1], f"missing required field '{path[-1]}'")
        elif kind == "extra_forbidden":
            diag = doc.error(path, "unknown field (not allowed here)")
        elif len(errs) > 1 and all(m for _, m in errs):
            names = [_MEMBER_NAMES.get(m[0], m[0]) for _, m in errs]
            diag = doc.error(path, f"expected {' or '.join(names)}, got {_show(err.get('input'))}", prefer_key=False)
        else:
            msg = err["msg"]
            if msg.startswith("Value error, "):
                msg = msg[len("Value error, "):]
            # a mapping is named by its key; a bad plain value is shown where it stands
            diag = doc.error(path, msg, prefer_key=isinstance(_at(data, path), dict))
        out.append(diag)
    return out


def _at(data: Any, path: tuple) -> Any:
    for part in path:
        try:
            data = data[part]
        except (KeyError, IndexError, TypeError):
            return None
    return data


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."
