r"""One rule for approximate statements ("about 20 %", "almost a factor of 17").

A printed approximate statement is a qualifier word and a printed number ``P``,
both data in ``papers/*.toml``: the number is the printed text of a ``given``
parameter (its digits are kept, as :class:`~betaverify.claims.transcription.PrintedNumber`
keeps them) and the word is the one flag of :data:`QUALIFIERS` set to ``"1"`` in the
same entry (``flags.about = "1"``). :func:`read` reads both.

The rule
--------
*Significant digits.* ``P`` is printed with ``s`` significant digits: from its first
nonzero digit to its last nonzero digit when it has no decimal point (the trailing
zeros of an integer are not significant: ``20`` and ``50`` have one, ``17`` two,
``100`` one), and to its last written digit when it has one (``17.0`` has three,
``0.50`` two). ``unit`` is the place value of the last significant digit
(``20``: 10; ``17``: 1; ``0.50``: 0.01); a number with no nonzero digit has unit 1
(for ``0``) or its last written place (``0.0``: 0.1).

*Two-sided words* (``about``, ``approximately``, ``roughly``, ``around``): ``x``
matches ``P`` when ``x`` rounds to ``P`` at ``s`` significant digits, i.e.
``|x - P| <= unit / 2``. The band is closed: a value exactly half a unit away rounds
to ``P`` under one of the two tie rules (half down), and the statement is not held
to a tie convention the paper does not state. This is the relative tolerance
``unit / (2 |P|)`` the printed digits give: 25 % for "about 20", 10 % for "about
50", 2.9 % for "almost 17".

*One-sided words* (``almost``, ``nearly``): "almost P" is "not quite P". ``x``
matches when it rounds to ``P`` as above *and* lies on the near side of ``P``
towards zero: ``P - unit/2 <= x <= P`` for ``P > 0`` (mirrored for ``P < 0``).
``x = P`` is accepted (the statement is not false when the value is reached).
So 17.17 is *not* "almost 17" (it rounds to 17 but exceeds it), 16.6 is.

Consequences, stated so a reader can check them: the rule accepts 17.5 % as
"about 20 %" (17.5 rounds to 20 at one significant digit; the trailing zero of
``20`` is not significant), and rejects 14.9 % and 25.1 %. A printed number whose
trailing zero is significant carries a decimal point in the transcription
(``20.``: two significant digits, band [19.5, 20.5]; ``20.0``: three).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from .transcription import Entry, PrintedNumber, TranscriptionError

__all__ = ["QUALIFIERS", "Approximate", "parse", "read", "significant", "unit_of"]

#: Qualifier word -> the side of ``P`` a value may lie on: ``"both"`` or ``"below"``
#: (towards zero from ``P``).
QUALIFIERS: dict[str, str] = {
    "about": "both",
    "approximately": "both",
    "roughly": "both",
    "around": "both",
    "almost": "below",
    "nearly": "below",
}


def significant(number: PrintedNumber) -> int:
    """The number of significant digits of a printed number, by the rule of this module
    (an integer's trailing zeros are not significant; after a decimal point every
    digit from the first nonzero one is). A number without a nonzero digit has 1."""
    body = number.text.lstrip("+-")
    whole, point, fraction = body.partition(".")
    digits = (whole + fraction).lstrip("0")
    if not point:
        digits = digits.rstrip("0")
    return max(len(digits), 1)


def unit_of(number: PrintedNumber) -> sympy.Rational:
    """The place value of the last significant digit of a printed number."""
    body = number.text.lstrip("+-")
    whole, point, fraction = body.partition(".")
    if point:
        return sympy.Rational(1, 10 ** len(fraction))
    stripped = whole.rstrip("0")
    if not stripped.strip("0"):  # "0", "000": no nonzero digit
        return sympy.Integer(1)
    return sympy.Integer(10) ** (len(whole) - len(stripped))


@dataclass(frozen=True)
class Approximate:
    """A printed approximate value: ``qualifier`` (a key of :data:`QUALIFIERS`) and ``printed``."""

    qualifier: str
    printed: PrintedNumber

    def __post_init__(self) -> None:
        if self.qualifier not in QUALIFIERS:
            raise ValueError(f"unknown qualifier {self.qualifier!r}; known: {', '.join(sorted(QUALIFIERS))}")

    @property
    def value(self) -> sympy.Rational:
        return self.printed.value

    @property
    def significant(self) -> int:
        return significant(self.printed)

    @property
    def unit(self) -> sympy.Rational:
        return unit_of(self.printed)

    @property
    def side(self) -> str:
        return QUALIFIERS[self.qualifier]

    def band(self) -> tuple[sympy.Rational, sympy.Rational]:
        """The closed interval ``[low, high]`` of values the statement accepts."""
        p, half = self.value, self.unit / 2
        low, high = p - half, p + half
        if self.side == "below":
            low, high = (p - half, p) if p >= 0 else (p, p + half)
        return low, high

    def rounds_to(self, x) -> bool:
        """``|x - P| <= unit / 2``: ``x`` rounds to the printed value at its significant digits."""
        return abs(sympy.Rational(x) - self.value) <= self.unit / 2

    def matches(self, x) -> bool:
        """Whether the exact value ``x`` (a rational or integer) makes the statement true."""
        low, high = self.band()
        x = sympy.Rational(x)
        return bool(low <= x <= high)

    def why(self, x) -> str:
        """One line on how ``x`` fares against the rule (for evidence)."""
        x = sympy.Rational(x)
        low, high = self.band()
        if self.matches(x):
            return f"{_show(x)} is in [{_show(low)}, {_show(high)}]"
        if self.rounds_to(x):
            return (f"{_show(x)} rounds to {self.printed.text} at {self.significant} significant "
                    f"digit{'s' if self.significant != 1 else ''} but is on the far side of it for '{self.qualifier}'")
        return f"{_show(x)} is outside [{_show(low)}, {_show(high)}]"

    def describe(self) -> str:
        """The rule as applied to this statement, in one line."""
        low, high = self.band()
        s = self.significant
        side = "" if self.side == "both" else f", at or {'below' if self.value >= 0 else 'above'} {self.printed.text}"
        return (f"'{self.qualifier} {self.printed.text}': {s} significant digit{'s' if s != 1 else ''} (unit "
                f"{_show(self.unit)}), so a value rounding to {self.printed.text}{side}: [{_show(low)}, {_show(high)}]")


def _show(x: sympy.Rational) -> str:
    x = sympy.Rational(x)
    return str(x.p) if x.q == 1 else _decimal(x)


def _decimal(x: sympy.Rational) -> str:
    """A short decimal for a rational: exact when it terminates within 6 places, else 4 significant digits."""
    for places in range(1, 7):
        scaled = x * 10**places
        if scaled.q == 1:
            text = f"{abs(scaled.p) // 10**places}.{abs(scaled.p) % 10**places:0{places}d}"
            return ("-" if x < 0 else "") + text
    return f"{float(x):.4g}"


def parse(qualifier: str, text: str) -> Approximate:
    """An :class:`Approximate` from a qualifier word and printed digits (raises ``ValueError``)."""
    return Approximate(qualifier, PrintedNumber.parse(text))


def read(entry: Entry, name: str) -> Approximate:
    """The approximate statement of ``entry``: the printed text of ``given.<name>`` and the one
    qualifier flag set to ``"1"``.

    Raises:
        TranscriptionError: when the entry sets no qualifier flag or more than one, or the
            given text is not a plain decimal number.
    """
    words = [w for w in QUALIFIERS if entry.flags.get(w)]
    if len(words) != 1:
        raise TranscriptionError(
            f"{entry.file}: entry {entry.key!r} must set exactly one qualifier flag to \"1\" "
            f"(one of {', '.join(QUALIFIERS)}), it sets {', '.join(words) or 'none'}")
    given = entry.raw.get("given") or {}
    text = given.get(name)
    if not isinstance(text, str):
        raise TranscriptionError(f"{entry.file}: entry {entry.key!r} has no given.{name}")
    try:
        return parse(words[0], text)
    except ValueError as exc:
        raise TranscriptionError(f"{entry.file}: entry {entry.key!r}, given.{name}: {exc}, got {text!r}") from None
