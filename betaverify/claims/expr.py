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
So does a formula whose exact value would be unreasonably large to compute
(formulas over :data:`MAX_FORMULA_CHARS` characters, number literals over :data:`MAX_NUMBER_CHARS` characters or with a decimal
exponent beyond :data:`MAX_DECIMAL_EXPONENT`, powers with a numeric exponent
beyond :data:`MAX_EXPONENT` or a result over about :data:`MAX_POWER_BITS` bits),
nesting deeper than :data:`MAX_DEPTH`, and a division by zero, including
``0^-1``: the parser must terminate quickly on any text, and a transcription
never needs such numbers.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import sympy

__all__ = ["ExprError", "FUNCTIONS", "parse_expr", "parse_name", "parse_assignment"]

#: Longest formula accepted (the transcriptions' longest is about 600 characters).
MAX_FORMULA_CHARS = 10_000
#: Longest number literal accepted (a printed decimal has a few dozen digits at most).
MAX_NUMBER_CHARS = 200
#: Largest ``|e|`` in a literal ``1.5e<e>``.
MAX_DECIMAL_EXPONENT = 400
#: Largest ``|n|`` of a numeric exponent ``x^n``.
MAX_EXPONENT = 1000
#: Bound on the bit size of an exact rational power (``10^1000`` is about 3300 bits).
MAX_POWER_BITS = 12000
#: Bound on the bit size of a number under a root (SymPy factors it to simplify the root).
MAX_ROOT_BITS = 512
#: Deepest nesting of parentheses, function arguments and exponents.
MAX_DEPTH = 100

FUNCTIONS: Mapping[str, Callable[[sympy.Expr], sympy.Expr]] = {
    "sqrt": sympy.sqrt,
    "abs": sympy.Abs,
}

_TOKEN = re.compile(
    r"""\s*(?:
        (?P<num>(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)
      | (?P<name>[A-Za-z_][A-Za-z_0-9]*)
      | (?P<op>:=|\*\*|[-+*/^(),\[\]])
    )""",
    re.VERBOSE,
)


_SPACE = re.compile(r"\s*")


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
        if _SPACE.match(text, pos).end() == len(text):  # not text[pos:].strip(): quadratic on long formulas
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
        if len(text) > MAX_FORMULA_CHARS:
            raise ExprError(f"formula of {len(text)} characters; at most {MAX_FORMULA_CHARS} are accepted")
        self.text = text
        self.scope = scope
        self.tokens = _tokenize(text)
        self.i = 0
        self.depth = 0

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
        negate = False
        while self.at_op("-", "+"):  # a loop, not recursion: "- - - x" must not exhaust the stack
            negate ^= self.take().text == "-"
        value = self.power()
        return -value if negate else value

    def nested(self, tok: _Token, parse: Callable[[], sympy.Expr]) -> sympy.Expr:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            self.fail(tok, f"formula nested deeper than {MAX_DEPTH} levels")
        value = parse()
        self.depth -= 1
        return value

    def power(self) -> sympy.Expr:
        base = self.atom()
        if self.at_op("^", "**"):
            tok = self.take()
            exponent = self.nested(tok, self.unary)
            self.check_power(tok, base, exponent)
            return base**exponent
        return base

    def check_power(self, tok: _Token, base: sympy.Expr, exponent: sympy.Expr) -> None:
        """Refuse powers whose exact value is infinite or too large to compute."""
        if not isinstance(exponent, sympy.Rational):
            return
        if base == 0 and exponent < 0:
            self.fail(tok, "division by zero (0 to a negative power)")
        if abs(exponent) > MAX_EXPONENT:
            self.fail(tok, f"exponent {exponent} is beyond +-{MAX_EXPONENT}")
        coefficient = sympy.sympify(base).as_coeff_Mul()[0]
        if isinstance(coefficient, sympy.Rational):
            bits = max(abs(coefficient.p).bit_length(), coefficient.q.bit_length())
            if bits * abs(exponent) > MAX_POWER_BITS:
                self.fail(tok, f"the exact power would exceed {MAX_POWER_BITS} bits")
            if not exponent.is_integer and bits > MAX_ROOT_BITS:
                self.fail(tok, f"a root of a number over {MAX_ROOT_BITS} bits is not simplified exactly here")

    def number(self, tok: _Token) -> sympy.Rational:
        mantissa, _, exponent = tok.text.lower().partition("e")
        if len(tok.text) > MAX_NUMBER_CHARS or (exponent and abs(int(exponent)) > MAX_DECIMAL_EXPONENT):
            self.fail(tok, f"number literal too long or too large (at most {MAX_NUMBER_CHARS} characters, "
                           f"decimal exponent within +-{MAX_DECIMAL_EXPONENT})")
        return sympy.Rational(tok.text)

    def atom(self) -> sympy.Expr:
        tok = self.take()
        if tok.kind == "num":
            return self.number(tok)
        if tok.kind == "op" and tok.text == "(":
            value = self.nested(tok, self.expression)
            self.expect(")")
            return value
        if tok.kind == "name":
            if self.at_op("(") and tok.text in FUNCTIONS:
                self.take()
                arg = self.nested(tok, self.expression)
                self.expect(")")
                if tok.text == "sqrt":
                    self.check_power(tok, arg, sympy.Rational(1, 2))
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
        if len(tok.text) > MAX_NUMBER_CHARS:
            self.fail(tok, f"index longer than {MAX_NUMBER_CHARS} digits")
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
    value = sympy.sympify(value) if not isinstance(value, sympy.Basic) else value
    if value.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
        raise ExprError(f"the formula has no finite value ({value})")
    return value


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
