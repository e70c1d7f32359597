"""A restricted parser for the formulas transcribed in ``papers/*.toml``.

The transcriptions are untrusted text, so they are never handed to ``eval`` or
``sympify``. This module accepts exactly:

* numbers: integers, decimals and scientific notation, read as exact rationals
  (``0.375`` is ``3/8``; ``1e-3`` is ``1/1000``);
* names bound in a scope (declared symbols, ``where`` definitions, procedure
  locals); a name may carry an integer index, ``c[-2,0]`` or ``V[1,2]``, which
  is part of the name;
* ``+ - * /``, powers written ``^`` or ``**`` (right-associative, binding
  tighter than unary minus, so ``-u^2`` is ``-(u^2)``), parentheses;
* the functions in :data:`FUNCTIONS`.

Anything else raises :class:`ExprError` with the offending text and column.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import sympy

__all__ = ["ExprError", "FUNCTIONS", "parse_expr", "parse_name", "parse_assignment"]

FUNCTIONS: Mapping[str, Callable[[sympy.Expr], sympy.Expr]] = {
    "sqrt": sympy.sqrt,
    "abs": sympy.Abs,
}

_TOKEN = re.compile(
    r"""\s*(?:
        (?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)
      | (?P<name>[A-Za-z_][A-Za-z_0-9]*)
      | (?P<op>:=|\*\*|[-+*/^(),\[\]])
    )""",
    re.VERBOSE,
)


class ExprError(ValueError):
    """The text is not a formula of the restricted form (message says where)."""


@dataclass(frozen=True)
class _Token:
    kind: str  # "num" | "name" | "op" | "end"
    text: str
    pos: int


def _tokenize(text: str) -> list[_Token]:
    tokens: list[_Token] = []
    pos = 0
    while pos < len(text):
        if text[pos:].strip() == "":
            break
        match = _TOKEN.match(text, pos)
        if match is None or match.end() == pos:
            bad = text[pos:].lstrip()
            raise ExprError(f"unexpected character {bad[:1]!r} at column {len(text) - len(bad) + 1}")
        kind = match.lastgroup
        assert kind is not None
        tokens.append(_Token(kind, match.group(kind), match.start(kind)))
        pos = match.end()
    tokens.append(_Token("end", "", len(text)))
    return tokens


class _Parser:
    def __init__(self, text: str, scope: Mapping[str, sympy.Expr]):
        if not isinstance(text, str):
            raise ExprError(f"expected a string formula, got {type(text).__name__}")
        self.text = text
        self.scope = scope
        self.tokens = _tokenize(text)
        self.i = 0

    # -- helpers -----------------------------------------------------------
    def peek(self) -> _Token:
        return self.tokens[self.i]

    def take(self) -> _Token:
        tok = self.tokens[self.i]
        self.i += 1
        return tok

    def expect(self, op: str) -> None:
        tok = self.take()
        if tok.kind != "op" or tok.text != op:
            self.fail(tok, f"expected {op!r}")

    def fail(self, tok: _Token, message: str) -> None:
        found = "end of text" if tok.kind == "end" else repr(tok.text)
        raise ExprError(f"{message}, found {found} at column {tok.pos + 1}")

    def at_op(self, *ops: str) -> bool:
        tok = self.peek()
        return tok.kind == "op" and tok.text in ops

    # -- grammar -----------------------------------------------------------
    def expression(self) -> sympy.Expr:
        value = self.term()
        while self.at_op("+", "-"):
            op = self.take().text
            rhs = self.term()
            value = value + rhs if op == "+" else value - rhs
        return value

    def term(self) -> sympy.Expr:
        value = self.unary()
        while self.at_op("*", "/"):
            tok = self.take()
            rhs = self.unary()
            if tok.text == "*":
                value = value * rhs
            else:
                if rhs == 0:
                    self.fail(tok, "division by zero")
                value = value / rhs
        return value

    def unary(self) -> sympy.Expr:
        if self.at_op("-"):
            self.take()
            return -self.unary()
        if self.at_op("+"):
            self.take()
            return self.unary()
        return self.power()

    def power(self) -> sympy.Expr:
        base = self.atom()
        if self.at_op("^", "**"):
            self.take()
            exponent = self.unary()
            return base**exponent
        return base

    def atom(self) -> sympy.Expr:
        tok = self.take()
        if tok.kind == "num":
            return sympy.Rational(tok.text)
        if tok.kind == "op" and tok.text == "(":
            value = self.expression()
            self.expect(")")
            return value
        if tok.kind == "name":
            if self.at_op("(") and tok.text in FUNCTIONS:
                self.take()
                arg = self.expression()
                self.expect(")")
                return FUNCTIONS[tok.text](arg)
            name = tok.text + self.index_suffix()
            if name not in self.scope:
                if self.at_op("("):
                    self.fail(tok, f"unknown function {tok.text!r}")
                raise ExprError(f"unknown symbol {name!r} at column {tok.pos + 1}")
            return self.scope[name]
        self.fail(tok, "expected a number, a name or '('")
        raise AssertionError("unreachable")

    def index_suffix(self) -> str:
        """An optional integer index ``[i, j, ...]`` that is part of a name."""
        if not self.at_op("["):
            return ""
        self.take()
        parts = [self.signed_int()]
        while self.at_op(","):
            self.take()
            parts.append(self.signed_int())
        self.expect("]")
        return "[" + ",".join(parts) + "]"

    def signed_int(self) -> str:
        sign = ""
        if self.at_op("-"):
            self.take()
            sign = "-"
        tok = self.take()
        if tok.kind != "num" or not tok.text.isdigit():
            self.fail(tok, "expected an integer index")
        return sign + str(int(tok.text))

    def finish(self) -> None:
        tok = self.peek()
        if tok.kind != "end":
            self.fail(tok, "unexpected text after the formula")


def parse_expr(text: str, scope: Mapping[str, sympy.Expr]) -> sympy.Expr:
    """Parse ``text`` into a SymPy expression over the names in ``scope``.

    Args:
        text: the formula, e.g. ``"(2 + 6*beta1*u)/delta"``.
        scope: the names the formula may use, mapped to their values.

    Returns:
        The exact SymPy expression.

    Raises:
        ExprError: for anything outside the restricted grammar, an unknown name,
            or a division by the literal zero.
    """
    parser = _Parser(text, scope)
    if parser.peek().kind == "end":
        raise ExprError("empty formula")
    value = parser.expression()
    parser.finish()
    return sympy.sympify(value) if not isinstance(value, sympy.Basic) else value


def parse_name(text: str) -> str:
    """Normalise a (possibly indexed) name such as ``"c[-2, 0]"`` to ``"c[-2,0]"``.

    Raises:
        ExprError: if ``text`` is not a single name.
    """
    parser = _Parser(text, {})
    tok = parser.take()
    if tok.kind != "name":
        parser.fail(tok, "expected a name")
    name = tok.text + parser.index_suffix()
    parser.finish()
    return name


def parse_assignment(text: str, scope: Mapping[str, sympy.Expr]) -> tuple[str, sympy.Expr]:
    """Parse one procedure statement ``target := formula``.

    Returns:
        The normalised target name and the value of the formula in ``scope``.

    Raises:
        ExprError: if the statement is not of that form.
    """
    if not isinstance(text, str):
        raise ExprError(f"expected a string statement, got {type(text).__name__}")
    head, sep, body = text.partition(":=")
    if not sep:
        raise ExprError("expected an assignment 'name := formula'")
    return parse_name(head.strip()), parse_expr(body, scope)
