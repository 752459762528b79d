"""YAML documents with source marks, read with YAML 1.2 core-schema scalars, within budgets.

PyYAML implements YAML 1.1, whose habits surprise users: ``1e-3`` is a string, ``no`` /
``on`` / ``yes`` are booleans, ``017`` is octal 15.  Here scalars resolve as in the YAML 1.2
core schema: ``1e-3`` is a float, only ``true``/``false`` are booleans (``no`` stays the
string ``"no"``), ``017`` is 17, ``0o17`` is 15, ``.inf`` / ``-.inf`` / ``.nan`` are floats.
An explicit tag must fit its value (``!!int 0b11``, ``!!float abc`` are errors: YAML 1.2 has
no binary integers); tags other than those of the core schema are errors.  Duplicate keys
are errors (PyYAML silently keeps the last one).  Merge keys (``<<: *base``) work; with
several merged mappings the first one that has a key wins, and an explicit key wins over all.

Only PyYAML's parser (libyaml when present) is used; nodes are composed here from its events
so that a document is checked against the budgets :data:`MAX_TEXT`, :data:`MAX_NODES` and
:data:`MAX_DEPTH` while it is read, and aliases are expanded only after the size and depth
of the expanded document are known: an alias bomb (a few hundred bytes that expand to 10^9
values) or a recursive alias (``&a {x: *a}``) is a located error, found in milliseconds.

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

#: The longest YAML text read: bytes of a file (read no further), characters of a text.  The
#: largest spec shipped has 10 kB; 4 MiB holds twice the numbers that :data:`MAX_NODES`
#: allows, and is read in milliseconds, so a huge file fails at once.
MAX_TEXT = 4 * 2**20

#: The most nodes (every mapping, sequence, key and scalar) of a document once its aliases
#: are expanded.  A node costs about 6 microseconds and 500 bytes (its value and its marks),
#: so a document within the budget is read in at most 1.5 s and 130 MB; specs written by
#: hand have a few hundred nodes, and a problem's dense 400 x 600 matrix is 240,000.
MAX_NODES = 250_000

#: The deepest nesting of a document once its aliases are expanded (specs are less than 10
#: deep; Python's recursion and the validators' stay far from their limits).
MAX_DEPTH = 100

_BASE = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

_CORE = "tag:yaml.org,2002:"
NULL, BOOL, INT, FLOAT, STR, MERGE = (_CORE + t for t in ("null", "bool", "int", "float", "str", "merge"))
_SEQ, _MAP = _CORE + "seq", _CORE + "map"

#: The core schema's scalars (YAML 1.2, 10.3.2), in the order implicit resolution tries them.
_PATTERNS = {
    NULL: re.compile(r"~|null|Null|NULL|"),
    BOOL: re.compile(r"true|True|TRUE|false|False|FALSE"),
    INT: re.compile(r"[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+"),
    FLOAT: re.compile(r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN)"),
    MERGE: re.compile(r"<<"),
}
_IMPLICIT = re.compile("|".join(f"(?P<{tag.replace(_CORE, '')}>{p.pattern})" for tag, p in _PATTERNS.items()))
_EXPECTED = {NULL: "a null (~, null or nothing)", BOOL: "a boolean (true or false)",
             INT: "an integer (YAML 1.2: decimal, 0o octal or 0x hexadecimal)", FLOAT: "a number"}


@dataclass(frozen=True, slots=True)
class Mark:
    """A place in a source: ``line`` and ``column`` are 1-based; line 0 stands for a source
    without lines (a ``--set KEY=VALUE`` override), shown by its name alone."""

    source: str
    line: int
    column: int

    def __str__(self) -> str:
        return f"{self.source}:{self.line}:{self.column}" if self.line else self.source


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


# -- composing: events -> nodes ------------------------------------------------------------
@dataclass(slots=True, eq=False)
class _Scalar:
    value: Any
    tag: str
    text: str
    mark: Mark


@dataclass(slots=True, eq=False)
class _Seq:
    items: list
    mark: Mark


@dataclass(slots=True, eq=False)
class _Map:
    pairs: list  # (key node, value node)
    mark: Mark


@dataclass(slots=True, eq=False)
class _Alias:
    anchor: str
    target: Any  # the anchored node
    mark: Mark


def _resolve(text: str) -> str:
    """The tag of a plain scalar without an explicit tag."""
    m = _IMPLICIT.fullmatch(text)
    return _CORE + m.lastgroup if m else STR


class _Composer:
    """The nodes of one document from the parser's events, counting nodes and depth."""

    def __init__(self, loader, source: str) -> None:
        self.loader, self.source = loader, source
        self.anchors: dict[str, Any] = {}
        self.count = 0
        self.has_aliases = False
        self.path: list = []  # where the node being composed stands, for messages

    def mark(self, m) -> Mark:
        return Mark(self.source, m.line + 1, m.column + 1)

    def error(self, m, message: str) -> SpecError:
        return SpecError([Diagnostic(self.mark(m), format_path(tuple(self.path)), message)])

    def document(self):
        """The single document's root node, or ``None`` for an empty stream."""
        events = self.loader
        events.get_event()  # stream start
        if events.check_event(yaml.StreamEndEvent):
            return None
        events.get_event()  # document start
        root = self.node(1)
        events.get_event()  # document end
        if not events.check_event(yaml.StreamEndEvent):
            raise self.error(events.peek_event().start_mark, "expected a single document, found another one ('---')")
        return root

    def node(self, depth: int):
        event = self.loader.get_event()
        if isinstance(event, yaml.AliasEvent):
            if event.anchor not in self.anchors:
                raise self.error(event.start_mark, f"undefined alias *{event.anchor} (no anchor &{event.anchor} before it)")
            self.has_aliases = True
            return _Alias(event.anchor, self.anchors[event.anchor], self.mark(event.start_mark))
        self.count += 1
        if self.count > MAX_NODES:
            raise self.error(event.start_mark, f"the document has more than {MAX_NODES:,} values, the budget of a spec "
                             "(humoto_cli.spec.yaml_loader.MAX_NODES)")
        if depth > MAX_DEPTH:
            raise self.error(event.start_mark, f"nested more than {MAX_DEPTH} deep (humoto_cli.spec.yaml_loader.MAX_DEPTH)")
        if isinstance(event, yaml.ScalarEvent):
            node = self.scalar(event)
            if event.anchor is not None:
                self.anchors[event.anchor] = node
        elif isinstance(event, yaml.SequenceStartEvent):
            node = self.collection(event, _Seq([], self.mark(event.start_mark)), _SEQ)
            self.items(node.items, depth)
        else:
            node = self.collection(event, _Map([], self.mark(event.start_mark)), _MAP)
            self.pairs(node.pairs, depth)
        return node

    def scalar(self, event) -> _Scalar:
        """A scalar node with its value (an explicit tag checked against the text)."""
        text, tag = event.value, event.tag
        if tag is None and event.implicit[0]:
            tag = _resolve(text)
        elif tag in (None, "!"):
            tag = STR
        elif tag not in _EXPECTED and tag != STR:
            raise self.error(event.start_mark, f"unsupported YAML tag {tag!r}")
        elif tag != STR and not _PATTERNS[tag].fullmatch(text):
            raise self.error(event.start_mark, f"{text!r} is not {_EXPECTED[tag]}, as its tag {tag.replace(_CORE, '!!')} says")
        try:
            value = _value(tag, text)
        except ValueError:  # more digits than Python converts (sys.get_int_max_str_digits)
            raise self.error(event.start_mark, f"an integer of {len(text)} digits is too long") from None
        return _Scalar(value, tag, text, self.mark(event.start_mark))

    def collection(self, event, node, tag: str):
        """``node`` after checking the collection's tag; anchored before its children are
        composed (so that an alias inside it is a cycle, found when aliases are measured)."""
        if event.tag not in (None, "!", tag):
            raise self.error(event.start_mark, f"unsupported YAML tag {event.tag!r}")
        if event.anchor is not None:
            self.anchors[event.anchor] = node
        return node

    def items(self, items: list, depth: int) -> None:
        while not self.loader.check_event(yaml.SequenceEndEvent):
            self.path.append(len(items))
            items.append(self.node(depth + 1))
            self.path.pop()
        self.loader.get_event()

    def pairs(self, pairs: list, depth: int) -> None:
        while not self.loader.check_event(yaml.MappingEndEvent):
            key = self.node(depth + 1)
            self.path.append(key.value if isinstance(key, _Scalar) else "?")
            pairs.append((key, self.node(depth + 1)))
            self.path.pop()
        self.loader.get_event()


# -- measuring: the size and depth of the document with its aliases expanded ---------------
class _Measure:
    """Sizes and depths of nodes with aliases expanded (memoised: a bomb costs what its
    text does), raising a located error at the alias that exceeds a budget or that refers
    to a node containing it."""

    def __init__(self) -> None:
        self.memo: dict[int, tuple[int, int]] = {}
        self.open: set[int] = set()

    def node(self, node, level: int, path: Path_) -> tuple[int, int]:
        """``(nodes, depth)`` of ``node``, which stands ``level`` deep at ``path``."""
        if isinstance(node, _Alias):
            return self.alias(node, level, path)
        if isinstance(node, _Scalar):
            return 1, 1
        if id(node) in self.memo:
            return self.memo[id(node)]
        self.open.add(id(node))
        size, depth = 1, 1
        for part, child in _children(node):
            n, d = self.node(child, level + 1, path + part)
            size, depth = size + n, max(depth, d + 1)
            if size > MAX_NODES:
                here = f" (*{child.anchor} here)" if isinstance(child, _Alias) else ""
                raise SpecError([Diagnostic(child.mark, format_path(path + part),
                                            f"with its aliases expanded{here} the document has more than {MAX_NODES:,} "
                                            "values, the budget of a spec (humoto_cli.spec.yaml_loader.MAX_NODES)")])
        self.open.discard(id(node))
        self.memo[id(node)] = (size, depth)
        return size, depth

    def alias(self, alias: _Alias, level: int, path: Path_) -> tuple[int, int]:
        """The size and depth of the node ``alias`` names, which must not contain it nor,
        expanded here, nest the document too deep."""
        target = alias.target
        if id(target) in self.open:
            raise SpecError([Diagnostic(alias.mark, format_path(path),
                                        f"recursive alias *{alias.anchor}: it stands inside the value it names "
                                        f"(&{alias.anchor} at line {target.mark.line}, column {target.mark.column})")])
        size, depth = self.node(target, level, path)
        if level + depth - 1 > MAX_DEPTH:
            raise SpecError([Diagnostic(alias.mark, format_path(path),
                                        f"with alias *{alias.anchor} expanded the document is nested more than {MAX_DEPTH} deep "
                                        "(humoto_cli.spec.yaml_loader.MAX_DEPTH)")])
        return size, depth  # (a target over the node budget raised while it was measured)


def _children(node):
    """``(path part, node)`` of the items of a sequence, or of the keys and values of a mapping."""
    if isinstance(node, _Seq):
        return (((i,), item) for i, item in enumerate(node.items))
    return (((k.value if isinstance(k, _Scalar) else "?",), n) for k, v in node.pairs for n in (k, v))


# -- building: nodes -> data and marks -----------------------------------------------------
def _value(tag: str, text: str) -> Any:
    """The value of a scalar whose text fits its tag ('<<' anywhere but as a key is text)."""
    if tag == NULL:
        return None
    if tag == BOOL:
        return text.lower() == "true"
    if tag == INT:
        if text.startswith("0o"):
            return int(text[2:], 8)
        return int(text[2:], 16) if text.startswith("0x") else int(text)
    if tag == FLOAT:
        low = text.lower()
        if low.endswith(".inf"):
            return float("-inf") if low.startswith("-") else float("inf")
        return float("nan") if low == ".nan" else float(text)
    return text


def _target(node):
    return node.target if isinstance(node, _Alias) else node


class _Builder:
    """Plain data and marks of a measured node tree (aliases expanded in place)."""

    def __init__(self, doc: Document) -> None:
        self.doc = doc

    def build(self, node, path: Path_) -> Any:
        self.doc.value_marks[path] = node.mark
        node = _target(node)
        if isinstance(node, _Scalar):
            return node.value
        if isinstance(node, _Seq):
            return [self.build(item, path + (i,)) for i, item in enumerate(node.items)]
        merges = [v for k, v in node.pairs if _is_merge(k)]
        out = self.merged(merges, path) if merges else {}
        self.doc.value_marks[path] = node.mark  # (building the merged mappings marked them here)
        explicit: set = set()
        for knode, vnode in node.pairs:
            if _is_merge(knode):
                continue
            kscalar = _target(knode)
            if not isinstance(kscalar, _Scalar):
                raise SpecError([Diagnostic(knode.mark, format_path(path), "a key must be a plain value")])
            key = kscalar.value
            kpath = path + (key,)
            if key in explicit:
                first = self.doc.key_marks[kpath]
                raise SpecError([Diagnostic(knode.mark, format_path(kpath), f"duplicate key (first at line {first.line})")])
            explicit.add(key)
            self.doc.key_marks[kpath] = knode.mark
            out[key] = self.build(vnode, kpath)
        return out

    def merged(self, merges: list, path: Path_) -> dict:
        """The entries of the mappings that the ``<<`` keys of the mapping at ``path`` name;
        the first mapping that has a key wins (they are built last to first, as PyYAML does)."""
        sources = []
        for m in merges:
            value = _target(m)
            items = [_target(v) for v in value.items] if isinstance(value, _Seq) else [value]
            if not all(isinstance(v, _Map) for v in items):
                raise SpecError([Diagnostic(m.mark, format_path(path), "a merge key '<<' takes a mapping or a list of mappings")])
            sources.extend(items)
        out: dict[Any, Any] = {}
        for source in reversed(sources):
            out.update(self.build(source, path))
        return out


def _is_merge(knode) -> bool:
    """A plain ``<<`` key (an alias to a ``<<`` scalar is the string)."""
    return isinstance(knode, _Scalar) and knode.tag == MERGE


# -- entry points --------------------------------------------------------------------------
def _compose(text: str, source: str):
    """The root node of ``text`` (``None`` when empty), measured against the budgets."""
    loader = _BASE(text)
    try:
        composer = _Composer(loader, source)
        root = composer.document()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = Mark(source, mark.line + 1, mark.column + 1) if mark else Mark(source, 1, 1)
        message = f"YAML syntax error: {exc.problem or exc.context}"
        if exc.context and exc.context_mark and exc.problem_mark:
            message += f" ({exc.context} that starts at line {exc.context_mark.line + 1}, column {exc.context_mark.column + 1})"
        raise SpecError([Diagnostic(where, "", message)]) from None
    except yaml.reader.ReaderError as exc:
        where = _position(text, source, exc.position)
        raise SpecError([Diagnostic(where, "", f"unacceptable character #x{exc.character:04x}: {exc.reason}")]) from None
    except yaml.YAMLError as exc:
        raise SpecError([Diagnostic(Mark(source, 1, 1), "", f"YAML error: {exc}")]) from None
    finally:
        loader.dispose()
    if root is not None and composer.has_aliases:
        _Measure().node(root, 1, ())
    return root


def _position(text: str, source: str, offset: int) -> Mark:
    """The mark of the character at ``offset`` of ``text``."""
    return Mark(source, text.count("\n", 0, offset) + 1, offset - text.rfind("\n", 0, offset))


def load_text(text: str, source: str) -> Document:
    """Parse one YAML document (``source`` names it in messages)."""
    if len(text) > MAX_TEXT:
        raise SpecError([Diagnostic(Mark(source, 1, 1), "", f"the text is longer than {MAX_TEXT:,} characters, the budget "
                                    "of a spec (humoto_cli.spec.yaml_loader.MAX_TEXT)")])
    try:
        root = _compose(text, source)
    except UnicodeError:
        raise SpecError([Diagnostic(Mark(source, 1, 1), "", "the text is not valid Unicode")]) from None
    if root is None:
        raise SpecError([Diagnostic(Mark(source, 1, 1), "", "the document is empty")])
    doc = Document(None, source)
    doc.data = _Builder(doc).build(root, ())
    return doc


def load_file(path: str | Path) -> Document:
    """:func:`load_text` of a UTF-8 file, of which no more than :data:`MAX_TEXT` bytes are read."""
    p = Path(path)
    try:
        with p.open("rb") as f:
            raw = f.read(MAX_TEXT + 1)
    except OSError as exc:
        raise SpecError([Diagnostic(Mark(str(p), 1, 1), "", f"cannot read the file: {exc.strerror or exc}")]) from None
    if len(raw) > MAX_TEXT:
        raise SpecError([Diagnostic(Mark(str(p), 1, 1), "", f"the file is larger than {MAX_TEXT // 2**20} MiB, the budget "
                                    "of a spec (humoto_cli.spec.yaml_loader.MAX_TEXT)")])
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise SpecError([Diagnostic(Mark(str(p), 1, 1), "", "the file is not UTF-8 text")]) from None
    return load_text(text, str(p))
