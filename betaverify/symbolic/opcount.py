"""Counting the arithmetic operations of printed procedures, as the papers count them.

The papers state costs such as "``4 + 6(p+1)`` additions/subtractions, ``5 + 8(p+1)``
multiplications and one division" (BD85) or "28 multiplication/divisions and 21
addition/subtractions" (BB83 §5.6). This module counts the operations of a
procedure *as written*: it parses each statement ``target := formula`` of the
restricted grammar of :mod:`betaverify.claims.expr` into a syntax tree (no SymPy
simplification, which would reorder and merge terms) and charges every node.

Cost model (each rule is what the papers' own counts assume; see the BD85 checks):

* ``a + b``, ``a - b``: one addition/subtraction;
* ``a * b``: one multiplication; ``a / b``: one division;
* ``a ^ n`` with a literal positive integer ``n``: the multiplications of
  square-and-multiply, ``floor(log2 n) + popcount(n) - 1`` (so ``x^2`` is 1 and
  ``x^3`` is 2, the same as repeated multiplication for ``n <= 3``);
  ``power="repeated"`` charges ``n - 1`` instead;
* unary minus: free on a constant (``-3`` is a literal), one subtraction on
  anything else (``negation="free"`` makes it free everywhere);
* sub-expressions made only of literals (``0.25``, ``2*3``) are folded: free;
* plain copies ``x := y`` and assignments themselves are free;
* ``sqrt``/``abs`` are counted separately in :attr:`OpCount.other`.

*Vectors.* An operation on ``d``-dimensional vectors is ``d`` scalar operations
(one per coordinate): ``V0 + V2`` costs ``d`` additions, ``tau * V1`` costs
``d`` multiplications. A name is a vector when the caller says so (``vectors=``:
a set of names, a regular expression matched against the whole name, or a
predicate); a procedure local takes the kind of the value assigned to it, so
only the inputs need declaring. Adding a scalar to a vector, multiplying two
vectors, or dividing by a vector is rejected (:class:`OpCountError`), because
the papers' procedures never do it and a count would be meaningless.

Counts are SymPy expressions (in ``d`` and in any symbol the caller multiplies
by, e.g. ``k`` calls or ``p + 1`` points), so they compare exactly with the
printed counts transcribed as ``counts`` in ``papers/*.toml``::

    >>> c = count_procedure(["T := tau3*(V2 - V0)", "W1 := V1 + T"], vectors={"V0", "V1", "V2"})
    >>> c.adds, c.mults, c.divs
    (2*d, d, 0)
    >>> (c * sympy.Symbol("k")).adds
    2*d*k
"""

from __future__ import annotations

import re
from collections.abc import Callable, Collection, Iterable, Mapping
from dataclasses import dataclass, field

import sympy

__all__ = [
    "D",
    "OpCount",
    "OpCountError",
    "StatementCount",
    "count_expression",
    "count_procedure",
    "count_statements",
    "reuse_named_products",
]

#: The spatial dimension of vector operands, as in the papers' "``7d`` additions".
D = sympy.Symbol("d")

_TOKEN = re.compile(
    r"""\s*(?:
        (?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)
      | (?P<name>[A-Za-z_][A-Za-z_0-9]*)
      | (?P<op>:=|\*\*|[-+*/^(),\[\]])
    )""",
    re.VERBOSE,
)
_FUNCTIONS = ("sqrt", "abs")


class OpCountError(ValueError):
    """The text cannot be counted (bad syntax, or an operation outside the cost model)."""


def _zero() -> sympy.Expr:
    return sympy.Integer(0)


@dataclass(frozen=True)
class OpCount:
    """Operation counts. Add counts with ``+``; ``count * n`` is ``n`` repetitions.

    Attributes:
        adds: additions and subtractions (and negations of non-constants).
        mults: multiplications (including those of powers).
        divs: divisions.
        other: further operations by name (``sqrt``, ``abs``, or calls the
            caller records), as ``((name, count), ...)`` sorted by name.
    """

    adds: sympy.Expr = field(default_factory=_zero)
    mults: sympy.Expr = field(default_factory=_zero)
    divs: sympy.Expr = field(default_factory=_zero)
    other: tuple[tuple[str, sympy.Expr], ...] = ()

    def __add__(self, rhs: OpCount) -> OpCount:
        if not isinstance(rhs, OpCount):
            return NotImplemented
        other = dict(self.other)
        for name, n in rhs.other:
            other[name] = sympy.expand(other.get(name, 0) + n)
        return OpCount(
            sympy.expand(self.adds + rhs.adds),
            sympy.expand(self.mults + rhs.mults),
            sympy.expand(self.divs + rhs.divs),
            tuple(sorted(other.items())),
        )

    def __mul__(self, times) -> OpCount:
        times = sympy.sympify(times)
        return OpCount(
            sympy.expand(self.adds * times),
            sympy.expand(self.mults * times),
            sympy.expand(self.divs * times),
            tuple((name, sympy.expand(n * times)) for name, n in self.other),
        )

    __rmul__ = __mul__

    @property
    def mult_div(self) -> sympy.Expr:
        """Multiplications plus divisions (BB83 counts them together)."""
        return sympy.expand(self.mults + self.divs)

    def as_dict(self) -> dict[str, sympy.Expr]:
        """``{"adds": ..., "mults": ..., "divs": ..., **other}``."""
        return {"adds": self.adds, "mults": self.mults, "divs": self.divs, **dict(self.other)}

    def __str__(self) -> str:
        parts = [f"{self.adds} add/sub", f"{self.mults} mult", f"{self.divs} div"]
        parts += [f"{n} {name}" for name, n in self.other]
        return ", ".join(parts)

    def markdown(self) -> str:
        """The counts as Markdown with inline math, ``$81 d + 1$ add/sub, ...`` (for reports)."""
        parts = [(self.adds, "add/sub"), (self.mults, "mult"), (self.divs, "div"), *((n, name) for name, n in self.other)]
        return ", ".join(f"${sympy.latex(sympy.sympify(n))}$ {name}" for n, name in parts)


@dataclass(frozen=True)
class StatementCount:
    """The count of one statement: its target, whether the target is a vector, its cost."""

    statement: str
    target: str
    vector: bool
    count: OpCount


# A node's value during counting: (cost, kind) with kind "const" | "scalar" | "vector".
_Value = tuple[OpCount, str]


def _as_predicate(vectors) -> Callable[[str], bool]:
    if vectors is None:
        return lambda name: False
    if callable(vectors) and not isinstance(vectors, (str, re.Pattern)):
        return vectors
    if isinstance(vectors, (str, re.Pattern)):
        pattern = re.compile(vectors)
        return lambda name: pattern.fullmatch(name) is not None
    names = frozenset(vectors)
    return lambda name: name in names


def _power_mults(n: int, rule: str) -> int:
    if rule == "repeated":
        return n - 1
    if rule == "binary":
        return n.bit_length() - 1 + bin(n).count("1") - 1
    raise ValueError(f"power rule must be 'binary' or 'repeated', got {rule!r}")


class _Counter:
    def __init__(
        self,
        text: str,
        kinds: Mapping[str, str],
        is_vector: Callable[[str], bool],
        d: sympy.Expr,
        power: str,
        negation: str,
    ):
        self.text = text
        self.kinds = kinds
        self.is_vector = is_vector
        self.d = d
        self.power = power
        self.negation = negation
        self.tokens = self._tokenize(text)
        self.i = 0

    @staticmethod
    def _tokenize(text: str) -> list[tuple[str, str, int]]:
        tokens, pos = [], 0
        while pos < len(text):
            if text[pos:].strip() == "":
                break
            match = _TOKEN.match(text, pos)
            if match is None or match.end() == pos:
                bad = text[pos:].lstrip()
                raise OpCountError(f"unexpected character {bad[:1]!r} at column {len(text) - len(bad) + 1} in {text!r}")
            kind = match.lastgroup
            tokens.append((kind, match.group(kind), match.start(kind)))
            pos = match.end()
        tokens.append(("end", "", len(text)))
        return tokens

    def peek(self):
        return self.tokens[self.i]

    def take(self):
        tok = self.tokens[self.i]
        self.i += 1
        return tok

    def at(self, *ops: str) -> bool:
        kind, text, _ = self.peek()
        return kind == "op" and text in ops

    def fail(self, message: str):
        kind, text, pos = self.peek()
        raise OpCountError(f"{message} at column {pos + 1} in {self.text!r}")

    def cost(self, kind: str, **ops) -> OpCount:
        scale = self.d if kind == "vector" else sympy.Integer(1)
        return OpCount(*(sympy.Integer(ops.get(k, 0)) * scale for k in ("adds", "mults", "divs")))

    # -- grammar (the precedence of betaverify.claims.expr) ---------------------
    def expression(self) -> _Value:
        value = self.term()
        while self.at("+", "-"):
            op = self.take()[1]
            rhs = self.term()
            value = self.combine(op, value, rhs)
        return value

    def term(self) -> _Value:
        value = self.unary()
        while self.at("*", "/"):
            op = self.take()[1]
            rhs = self.unary()
            value = self.combine(op, value, rhs)
        return value

    def unary(self) -> _Value:
        if self.at("-"):
            self.take()
            cost, kind = self.unary()
            if kind == "const" or self.negation == "free":
                return cost, kind
            return cost + self.cost(kind, adds=1), kind
        if self.at("+"):
            self.take()
            return self.unary()
        return self.power_()

    def power_(self) -> _Value:
        base = self.atom()
        if self.at("^", "**"):
            self.take()
            if not self.peek()[0] == "num" or not self.peek()[1].isdigit() or int(self.peek()[1]) < 1:
                self.fail("only literal positive integer exponents can be counted")
            n = int(self.take()[1])
            cost, kind = base
            if kind == "const":
                return cost, kind
            if kind == "vector":
                self.fail("a vector cannot be raised to a power")
            return cost + self.cost(kind, mults=_power_mults(n, self.power)), kind
        return base

    def atom(self) -> _Value:
        kind, text, _ = self.take()
        if kind == "num":
            return OpCount(), "const"
        if kind == "op" and text == "(":
            value = self.expression()
            if not self.at(")"):
                self.fail("expected ')'")
            self.take()
            return value
        if kind == "name":
            if self.at("(") and text in _FUNCTIONS:
                self.take()
                cost, arg_kind = self.expression()
                if not self.at(")"):
                    self.fail("expected ')'")
                self.take()
                if arg_kind == "const":
                    return cost, "const"
                if arg_kind == "vector":
                    self.fail(f"{text} of a vector cannot be counted")
                return cost + OpCount(other=((text, sympy.Integer(1)),)), arg_kind
            name = text + self.index_suffix()
            if name in self.kinds:
                return OpCount(), self.kinds[name]
            return OpCount(), "vector" if self.is_vector(name) else "scalar"
        self.i -= 1
        self.fail("expected a number, a name or '('")

    def index_suffix(self) -> str:
        if not self.at("["):
            return ""
        self.take()
        parts = [self.signed_int()]
        while self.at(","):
            self.take()
            parts.append(self.signed_int())
        if not self.at("]"):
            self.fail("expected ']'")
        self.take()
        return "[" + ",".join(parts) + "]"

    def signed_int(self) -> str:
        sign = ""
        if self.at("-"):
            self.take()
            sign = "-"
        kind, text, _ = self.take()
        if kind != "num" or not text.isdigit():
            self.i -= 1
            self.fail("expected an integer index")
        return sign + str(int(text))

    def combine(self, op: str, lhs: _Value, rhs: _Value) -> _Value:
        (lc, lk), (rc, rk) = lhs, rhs
        total = lc + rc
        if lk == "const" and rk == "const":
            return total, "const"
        if op in "+-":
            if {lk, rk} == {"vector", "scalar"} or {lk, rk} == {"vector", "const"}:
                self.fail(f"'{op}' of a vector and a scalar cannot be counted")
            kind = "vector" if "vector" in (lk, rk) else "scalar"
            return total + self.cost(kind, adds=1), kind
        if op == "*":
            if lk == "vector" and rk == "vector":
                self.fail("a product of two vectors cannot be counted")
            kind = "vector" if "vector" in (lk, rk) else "scalar"
            return total + self.cost(kind, mults=1), kind
        if rk == "vector":
            self.fail("division by a vector cannot be counted")
        kind = "vector" if lk == "vector" else "scalar"
        return total + self.cost(kind, divs=1), kind

    def finish(self) -> None:
        if self.peek()[0] != "end":
            self.fail("unexpected text after the formula")


def count_expression(
    text: str,
    *,
    vectors=None,
    kinds: Mapping[str, str] | None = None,
    d: sympy.Expr = D,
    power: str = "binary",
    negation: str = "sub",
) -> tuple[OpCount, bool]:
    """Count the operations of one formula.

    Args:
        text: a formula of the restricted grammar, e.g. ``"tau1*(V0 + V2) + tau2*V1"``.
        vectors: which names are ``d``-vectors (set of names, regex, or predicate).
        kinds: known kinds of names (``"scalar"``, ``"vector"`` or ``"const"``),
            overriding ``vectors``; used for procedure locals.
        d: the dimension symbol vector operations are multiplied by.
        power: ``"binary"`` (square-and-multiply) or ``"repeated"`` (``n - 1``).
        negation: ``"sub"`` (unary minus of a non-constant is one subtraction) or ``"free"``.

    Returns:
        ``(count, is_vector)``: the operations, and whether the value is a vector.

    Raises:
        OpCountError: on malformed text or an operation outside the cost model.
    """
    if negation not in ("sub", "free"):
        raise ValueError(f"negation must be 'sub' or 'free', got {negation!r}")
    if power not in ("binary", "repeated"):
        raise ValueError(f"power must be 'binary' or 'repeated', got {power!r}")
    counter = _Counter(text, dict(kinds or {}), _as_predicate(vectors), sympy.sympify(d), power, negation)
    if counter.peek()[0] == "end":
        raise OpCountError(f"empty formula {text!r}")
    cost, kind = counter.expression()
    counter.finish()
    return cost, kind == "vector"


def count_statements(
    body: Iterable[str],
    *,
    vectors=None,
    d: sympy.Expr = D,
    power: str = "binary",
    negation: str = "sub",
) -> list[StatementCount]:
    """Count each statement ``target := formula`` of a procedure, in order.

    A target takes the kind (vector or scalar) of its value, so later statements
    that read it are charged accordingly.

    Raises:
        OpCountError: naming the statement that cannot be counted.
    """
    predicate = _as_predicate(vectors)
    kinds: dict[str, str] = {}
    out = []
    for statement in body:
        head, sep, formula = statement.partition(":=")
        if not sep:
            raise OpCountError(f"expected an assignment 'name := formula', got {statement!r}")
        target = re.sub(r"\s+", "", head)
        if not re.fullmatch(r"[A-Za-z_][A-Za-z_0-9]*(\[-?\d+(,-?\d+)*\])?", target):
            raise OpCountError(f"the target of {statement!r} is not a name")
        count, is_vector = count_expression(formula, vectors=predicate, kinds=kinds, d=d, power=power, negation=negation)
        kinds[target] = "vector" if is_vector else "scalar"
        out.append(StatementCount(statement, target, is_vector, count))
    return out


def count_procedure(
    body: Iterable[str],
    *,
    vectors=None,
    d: sympy.Expr = D,
    power: str = "binary",
    negation: str = "sub",
) -> OpCount:
    """The total operations of a procedure body (see :func:`count_statements`).

    Args:
        body: the statements, e.g. ``Procedure.body`` of a transcribed procedure.
        vectors: which input names are ``d``-vectors.
        d, power, negation: as in :func:`count_expression`.

    Returns:
        The summed :class:`OpCount`.
    """
    total = OpCount()
    for item in count_statements(body, vectors=vectors, d=d, power=power, negation=negation):
        total = total + item.count
    return total


#: A right-hand side that is one product of two names, ``tau5*V[2,1]``.
_NAMED_PRODUCT = re.compile(r"^\s*([A-Za-z_]\w*(?:\[[^\]]*\])?)\s*\*\s*([A-Za-z_]\w*(?:\[[^\]]*\])?)\s*$")


def reuse_named_products(body: Iterable[str]) -> tuple[list[str], list[tuple[str, str, str]]]:
    """The statements with every later occurrence of a product already assigned to a name
    (``T21 := tau5*V[2,1]``) replaced by that name, and the replacements made as
    ``(statement target, product, name)``: what a procedure costs when it does not
    recompute a product it has named. A product is forgotten once its name or one of its
    factors is assigned again.
    """
    named: dict[str, str] = {}
    out, reused = [], []
    for statement in body:
        target, _, formula = (part.strip() for part in statement.partition(":="))
        for product, name in named.items():
            pattern = re.compile(r"(?<![\w\]])" + re.escape(product) + r"(?![\w\[])")
            formula, n = pattern.subn(name, formula)
            if n:
                reused.append((target, product, name))
        out.append(f"{target} := {formula}")
        named = {p: n for p, n in named.items() if n != target and not re.search(rf"(?<!\w){re.escape(target)}(?![\w\[])", p)}
        if m := _NAMED_PRODUCT.match(formula):
            named[f"{m.group(1)}*{m.group(2)}"] = target
    return out, reused


def _summary(counts: Collection[StatementCount]) -> str:  # pragma: no cover - debugging aid
    return "\n".join(f"{c.target:>10} {'vec' if c.vector else 'sca'}  {c.count}" for c in counts)
