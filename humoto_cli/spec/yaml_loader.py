"""YAML documents with source marks, read with YAML 1.2 core-schema scalars.

PyYAML implements YAML 1.1, whose habits surprise users: ``1e-3`` is a string, ``no`` /
``on`` / ``yes`` are booleans, ``017`` is octal 15.  Here scalars resolve as in the YAML 1.2
core schema: ``1e-3`` is a float, only ``true``/``false`` are booleans (``no`` stays the
string ``"no"``), ``017`` is 17, ``0o17`` is 15, ``.inf`` / ``-.inf`` / ``.nan`` are floats.
Duplicate keys are errors (PyYAML silently keeps the last one).

Every key and value keeps its ``file:line:column`` so that errors found later (by pydantic or
by semantic checks) can point at the place in the file.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ..errors import Diagnostic, SpecError

_BASE = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Yaml12Loader(_BASE):  # type: ignore[misc, valid-type]
    """Composes nodes with YAML 1.2 core-schema implicit tags."""


_Yaml12Loader.yaml_implicit_resolvers = {}
_RESOLVERS = [
    ("tag:yaml.org,2002:merge", r"^(?:<<)$", ["<"]),
    ("tag:yaml.org,2002:null", r"^(?:~|null|Null|NULL|)$", list("~nN") + [""]),
    ("tag:yaml.org,2002:bool", r"^(?:true|True|TRUE|false|False|FALSE)$", list("tTfF")),
    ("tag:yaml.org,2002:int", r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$", list("-+0123456789")),
    (
        "tag:yaml.org,2002:float",
        r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$",
        list("-+.0123456789"),
    ),
]
for _tag, _regexp, _first in _RESOLVERS:
    _Yaml12Loader.add_implicit_resolver(_tag, re.compile(_regexp), _first)


@dataclass(frozen=True)
class Mark:
    source: str
    line: int  # 1-based
    column: int  # 1-based

    def __str__(self) -> str:
        return f"{self.source}:{self.line}:{self.column}"


Path_ = tuple[Any, ...]


@dataclass
class Document:
    """Plain data (dicts, lists, scalars) and the marks of its keys and values by path."""

    data: Any
    source: str
    key_marks: dict[Path_, Mark] = field(default_factory=dict)
    value_marks: dict[Path_, Mark] = field(default_factory=dict)

    def mark(self, path: Path_, prefer_key: bool = True) -> Mark:
        """The mark of the deepest prefix of ``path`` that is in the document (the key's
        mark for a mapping entry when ``prefer_key``, else its value's)."""
        for end in range(len(path), -1, -1):
            p = tuple(path[:end])
            if prefer_key and p in self.key_marks:
                return self.key_marks[p]
            if p in self.value_marks:
                return self.value_marks[p]
        return Mark(self.source, 1, 1)

    def error(self, path: Path_, message: str, prefer_key: bool = True) -> Diagnostic:
        return Diagnostic(self.mark(path, prefer_key), format_path(path), message)


def format_path(path: Path_) -> str:
    """``('tasks', 'track', 'equals')`` -> ``tasks.track.equals``; ints as ``[i]``."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _mark(source: str, m: yaml.Mark) -> Mark:
    return Mark(source, m.line + 1, m.column + 1)


def _scalar(node: yaml.ScalarNode, doc: Document, path: Path_) -> Any:
    tag, value = node.tag, node.value
    if tag == "tag:yaml.org,2002:null":
        return None
    if tag == "tag:yaml.org,2002:bool":
        return value.lower() == "true"
    if tag == "tag:yaml.org,2002:int":
        v = value.replace("_", "")
        if v.startswith("0o"):
            return int(v[2:], 8)
        return int(v, 16) if v.startswith("0x") else int(v)
    if tag == "tag:yaml.org,2002:float":
        v = value.lower()
        if v.endswith(".inf"):
            return float("-inf") if v.startswith("-") else float("inf")
        return float("nan") if v == ".nan" else float(value)
    if tag == "tag:yaml.org,2002:str":
        return value
    raise SpecError([doc.error(path, f"unsupported YAML tag {tag!r}", prefer_key=False)])


def _build(node: yaml.Node, doc: Document, path: Path_, loader: _Yaml12Loader) -> Any:
    doc.value_marks[path] = _mark(doc.source, node.start_mark)
    if isinstance(node, yaml.MappingNode):
        loader.flatten_mapping(node)  # '<<' merge keys
        out: dict[Any, Any] = {}
        for knode, vnode in node.value:
            if not isinstance(knode, yaml.ScalarNode):
                raise SpecError([Diagnostic(_mark(doc.source, knode.start_mark), format_path(path), "a key must be a plain value")])
            key = _scalar(knode, doc, path)
            kpath = path + (key,)
            if key in out:
                first = doc.key_marks[kpath]
                raise SpecError([Diagnostic(_mark(doc.source, knode.start_mark), format_path(kpath),
                                            f"duplicate key (first at line {first.line})")])
            doc.key_marks[kpath] = _mark(doc.source, knode.start_mark)
            out[key] = _build(vnode, doc, kpath, loader)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_build(item, doc, path + (i,), loader) for i, item in enumerate(node.value)]
    return _scalar(node, doc, path)


def load_text(text: str, source: str) -> Document:
    """Parse one YAML document (``source`` names it in messages)."""
    loader = _Yaml12Loader(text)
    try:
        root = loader.get_single_node()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = _mark(source, mark) if mark else Mark(source, 1, 1)
        message = f"YAML syntax error: {exc.problem or exc.context}"
        if exc.context and exc.context_mark and exc.problem_mark:
            started = _mark(source, exc.context_mark)
            message += f" ({exc.context} that starts at line {started.line}, column {started.column})"
        raise SpecError([Diagnostic(where, "", message)]) from None
    except yaml.YAMLError as exc:
        raise SpecError([Diagnostic(Mark(source, 1, 1), "", f"YAML error: {exc}")]) from None
    finally:
        loader.dispose()
    doc = Document(None, source)
    if root is None:
        raise SpecError([Diagnostic(Mark(source, 1, 1), "", "the document is empty")])
    doc.data = _build(root, doc, (), loader)
    return doc


def load_file(path: str | Path) -> Document:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise SpecError([Diagnostic(Mark(str(p), 1, 1), "", f"cannot read the file: {exc.strerror or exc}")]) from None
    except UnicodeDecodeError:
        raise SpecError([Diagnostic(Mark(str(p), 1, 1), "", "the file is not UTF-8 text")]) from None
    return load_text(text, str(p))
