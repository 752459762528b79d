"""The small expression grammar of controller specs (never ``eval``).

::

    expr     := ['-'] term (('+' | '-') term)*
    term     := factor ('*' factor)*          (at most one factor that is not a number)
    factor   := NUMBER | NAME selector* | '(' expr ')'
    selector := '.' NAME | '[' INT ']' | '[' [INT] ':' [INT] [':' [INT]] ']'

Names are the expressions the model provides at every control step (``com_velocity``,
``cop``, ...) and those the spec defines from them.  ``.NAME`` keeps the rows of one named
component of every period (``.x`` / ``.y`` of an expression made of [x, y] pairs, ``.vx`` of
a linear system's state whose components are named so); ``[i]`` and ``[a:b:c]`` select rows
as in Python.
Parsing produces a tree once; :func:`evaluate` maps it onto the step's expressions.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Callable, Union

from ..mpc.affine import Affine

_TOKEN = re.compile(r"(?:(?P<num>\d+\.?\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?)|(?P<name>[A-Za-z_]\w*)"
                    r"|(?P<op>[-+*()\[\]:.]))")


class ExpressionError(ValueError):
    """A syntax error; ``column`` is 1-based inside the expression text."""

    def __init__(self, message: str, column: int) -> None:
        super().__init__(message)
        self.column = column


@dataclass(frozen=True)
class Name:
    name: str
    column: int


@dataclass(frozen=True)
class Select:
    base: Node
    index: Union[int, slice, str]  # str: a component name


@dataclass(frozen=True)
class Scale:
    factor: float
    base: Node


@dataclass(frozen=True)
class Sum:
    terms: tuple[tuple[int, Node], ...]  # (sign, node)


Node = Union[Name, Select, Scale, Sum, float]


def _tokens(text: str) -> list[tuple[str, str, int]]:
    out, pos = [], 0
    while True:
        while pos < len(text) and text[pos].isspace():
            pos += 1
        if pos == len(text):
            return out
        m = _TOKEN.match(text, pos)
        if not m:
            raise ExpressionError(f"unexpected character {text[pos]!r}", pos + 1)
        kind = m.lastgroup
        out.append((kind, m.group(kind), pos + 1))
        pos = m.end()


class _Parser:
    def __init__(self, text: str) -> None:
        self.toks = _tokens(text)
        self.i = 0
        self.end = len(text) + 1

    def peek(self, value: str | None = None) -> bool:
        return self.i < len(self.toks) and (value is None or self.toks[self.i][1] == value)

    def take(self, value: str | None = None) -> tuple[str, str, int]:
        if not self.peek(value):
            col = self.toks[self.i][2] if self.i < len(self.toks) else self.end
            found = repr(self.toks[self.i][1]) if self.i < len(self.toks) else "the end"
            raise ExpressionError(f"expected {value!r}, found {found}" if value else f"unexpected {found}", col)
        self.i += 1
        return self.toks[self.i - 1]

    def expr(self) -> Node:
        terms = []
        sign = -1 if self.peek("-") and self.take("-") else 1
        terms.append((sign, self.term()))
        while self.peek("+") or self.peek("-"):
            sign = 1 if self.take()[1] == "+" else -1
            terms.append((sign, self.term()))
        return terms[0][1] if len(terms) == 1 and terms[0][0] == 1 else Sum(tuple(terms))

    def term(self) -> Node:
        factors = [self.factor()]
        while self.peek("*"):
            col = self.take("*")[2]
            factors.append(self.factor())
            if sum(not isinstance(f, float) for f in factors) > 1:
                raise ExpressionError("only a number may multiply an expression (the result must be affine)", col)
        k, node = 1.0, None
        for f in factors:
            if isinstance(f, float):
                k *= f
            else:
                node = f
        if node is None:
            return k
        return node if k == 1.0 else Scale(k, node)

    def factor(self) -> Node:
        if self.peek("("):
            self.take("(")
            node = self.expr()
            self.take(")")
        elif self.i < len(self.toks) and self.toks[self.i][0] == "num":
            return float(self.take()[1])
        elif self.i < len(self.toks) and self.toks[self.i][0] == "name":
            _, name, col = self.take()
            node = Name(name, col)
        else:
            self.take("a name, a number or '('")
        while self.peek(".") or self.peek("["):
            node = self.selector(node)
        return node

    def _int(self) -> int | None:
        neg = self.peek("-") and bool(self.take("-"))
        if self.i < len(self.toks) and self.toks[self.i][0] == "num" and self.toks[self.i][1].isdigit():
            v = int(self.take()[1])
            return -v if neg else v
        if neg:
            self.take("an integer")
        return None

    def selector(self, node: Node) -> Node:
        if self.take()[1] == ".":
            if not (self.i < len(self.toks) and self.toks[self.i][0] == "name"):
                self.take("a component name")
            return Select(node, self.take()[1])
        parts = [self._int()]
        while self.peek(":"):
            self.take(":")
            parts.append(self._int())
        self.take("]")
        if len(parts) == 1:
            if parts[0] is None:
                self.take("an index")
            return Select(node, parts[0])
        if len(parts) > 3:
            raise ExpressionError("a slice has at most start:stop:step", self.toks[self.i - 1][2])
        return Select(node, slice(*parts))


def parse(text: str) -> Node:
    p = _Parser(text)
    node = p.expr()
    if p.i < len(p.toks):
        raise ExpressionError(f"unexpected {p.toks[p.i][1]!r}", p.toks[p.i][2])
    return node


def names(node: Node) -> list[Name]:
    if isinstance(node, Name):
        return [node]
    if isinstance(node, Select):
        return names(node.base)
    if isinstance(node, Scale):
        return names(node.base)
    if isinstance(node, Sum):
        return [n for _, t in node.terms for n in names(t)]
    return []


def evaluate(node: Node, lookup: Callable[[str], Affine]) -> Affine:
    """The affine expression of ``node``; plain numbers are not expressions on their own."""
    if isinstance(node, Name):
        return lookup(node.name)
    if isinstance(node, Select):
        base = evaluate(node.base, lookup)
        return base.component(node.index) if isinstance(node.index, str) else base.select(node.index)
    if isinstance(node, Scale):
        return evaluate(node.base, lookup).scale(node.factor)
    if isinstance(node, Sum):
        out = None
        for sign, t in node.terms:
            if isinstance(t, float):
                raise ValueError("a constant term: write constants as a task's target instead")
            e = evaluate(t, lookup)
            e = e if sign > 0 else -e
            out = e if out is None else out + e
        return out
    raise ValueError("a number is not an expression of the decision variables")
