"""Loading what the papers print: ``papers/<paper>.toml``.

A transcription is data. Each paper has a main file ``papers/bb83.toml`` (with
the ``[paper]`` table) and may be split into part files ``papers/bb83.<part>.toml``
that add entries and symbols. Layout of a file::

    [paper]                      # main file only
    id = "BB83"
    title = "..."
    citation = "..."             # optional, shown in the report
    sections = ["3", "4"]        # optional: section order for the report

    [symbols]                    # name = domain, used to pick witnesses
    u = "real"
    beta1 = "positive"

    [entry.E17]
    section = "4"                # section of the paper
    label = "E17"                # equation / program / procedure as printed
    what = "..."                 # our one-line paraphrase of what is printed
    note = "..."                 # optional: transcription remarks (garbling, ...)
    where = { delta = "beta2 + 2*beta1^3 + 4*beta1^2 + 4*beta1 + 2" }
    exprs = { b1 = "2*u^3/delta" }        # printed formulas
    matrices = { C = [["2", "beta2 + 8"], ["-6", "0"]] }
    numbers = { lbot = "0.3075669231657496" }   # printed decimals, as strings
    given = { alcc = "5" }                # parameters of a printed statement
    flags = { LU_transposed = "0" }       # printed yes/no choices, "0" or "1"
    counts = { adds = "4 + 6*(p+1)" }     # printed operation counts
    equations = { e1 = "b[1,1,1] = b[0,1,0]" }  # printed equations, lhs = rhs
    procedures = { compute_c = { inputs = ["beta2"], body = ["gamma := 1/(beta2 + 12)"] } }

Every formula is parsed by :mod:`betaverify.claims.expr` when the file is
loaded, so a malformed file fails at once with the file, the entry, the key and
the offending text.
"""

from __future__ import annotations

import tomllib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import sympy

from .expr import ExprError, parse_assignment, parse_expr, parse_name

__all__ = [
    "DOMAINS",
    "Entry",
    "PrintedNumber",
    "Procedure",
    "Transcription",
    "TranscriptionError",
    "load_paper",
]

#: Domains a declared symbol may have. They carry no SymPy assumptions (so the
#: symbols are the plain ``sympy.Symbol(name)`` that derivations use); they
#: guide the choice of witness points.
DOMAINS = ("real", "positive", "nonnegative", "integer", "natural")

_ENTRY_KEYS = {
    "section",
    "label",
    "what",
    "note",
    "where",
    "exprs",
    "matrices",
    "numbers",
    "given",
    "flags",
    "counts",
    "equations",
    "procedures",
}


class TranscriptionError(ValueError):
    """A transcription file is missing, malformed, or asked for what it lacks."""


@dataclass(frozen=True)
class PrintedNumber:
    """A decimal number as printed, with its digits kept.

    Attributes:
        text: the digits exactly as printed, e.g. ``"-0.4224425847634948"``.
        value: the exact rational value of ``text``.
        significant_digits: how many significant digits were printed.
        decimals: how many digits follow the decimal point.
    """

    text: str
    value: sympy.Rational
    significant_digits: int
    decimals: int

    @classmethod
    def parse(cls, text: str) -> PrintedNumber:
        body = text.strip()
        body = body[1:] if body[:1] in ("+", "-") else body  # one sign at most: "+-5" is not a number
        if not any(c.isdigit() for c in body) or any(c not in "0123456789." for c in body) or body.count(".") > 1:
            raise ExprError("a printed number must be plain decimal digits, e.g. '-0.4224'")
        if len(body) > 1000:  # Python refuses to convert very long digit strings exactly
            raise ExprError(f"a printed number has at most 1000 digits, this one {len(body)}")
        digits = body.replace(".", "").lstrip("0")
        decimals = len(body.partition(".")[2])
        return cls(text.strip(), sympy.Rational(text.strip()), max(len(digits), 1), decimals)


@dataclass(frozen=True)
class Procedure:
    """A printed procedure as a list of assignments ``target := formula``.

    Attributes:
        name: the procedure name.
        inputs: declared symbols the procedure reads.
        body: the statements, as printed (transcribed into the restricted form).
    """

    name: str
    inputs: tuple[str, ...]
    body: tuple[str, ...]

    def run(self, inputs: Mapping[str, sympy.Expr]) -> dict[str, sympy.Expr]:
        """Execute the statements in order with exact arithmetic.

        Args:
            inputs: a value for every name in :attr:`inputs` (and any other name
                the statements read before assigning it).

        Returns:
            Every assigned name mapped to its final value.

        Raises:
            ExprError: if a statement reads a name that has no value.
        """
        scope: dict[str, sympy.Expr] = dict(inputs)
        assigned: dict[str, sympy.Expr] = {}
        for statement in self.body:
            target, value = parse_assignment(statement, scope)
            scope[target] = value
            assigned[target] = value
        return assigned


@dataclass(frozen=True)
class Entry:
    """One transcribed item of a paper (an equation, program, procedure, ...)."""

    paper: str
    key: str
    file: str
    section: str
    label: str
    what: str
    note: str
    where: Mapping[str, sympy.Expr]
    exprs: Mapping[str, sympy.Expr]
    matrices: Mapping[str, sympy.Matrix]
    numbers: Mapping[str, PrintedNumber]
    given: Mapping[str, sympy.Expr]
    counts: Mapping[str, sympy.Expr]
    equations: Mapping[str, sympy.Expr]
    procedures: Mapping[str, Procedure]
    display: Mapping[str, sympy.Expr] = field(repr=False)
    raw: Mapping[str, object] = field(repr=False)
    flags: Mapping[str, bool] = field(default_factory=dict)

    def _get(self, table: str, name: str):
        items = getattr(self, table)
        if name not in items:
            have = ", ".join(sorted(items)) or "none"
            raise TranscriptionError(
                f"{self.file}: entry {self.key!r} has no {table}.{name} (it has: {have})"
            )
        return items[name]

    def expr(self, name: str) -> sympy.Expr:
        """The printed formula ``exprs.<name>``, with ``where`` definitions substituted."""
        return self._get("exprs", name)

    def matrix(self, name: str) -> sympy.Matrix:
        """The printed matrix ``matrices.<name>``, with ``where`` definitions substituted."""
        return self._get("matrices", name)

    def number(self, name: str) -> PrintedNumber:
        """The printed decimal ``numbers.<name>``."""
        return self._get("numbers", name)

    def parameter(self, name: str) -> sympy.Expr:
        """The printed parameter ``given.<name>``."""
        return self._get("given", name)

    def flag(self, name: str) -> bool:
        """The printed yes/no choice ``flags.<name>``."""
        return self._get("flags", name)

    def count(self, name: str) -> sympy.Expr:
        """The printed operation count ``counts.<name>``."""
        return self._get("counts", name)

    def equation(self, name: str) -> sympy.Expr:
        """The printed equation ``equations.<name>`` as ``lhs - rhs`` (zero when it holds)."""
        return self._get("equations", name)

    def procedure(self, name: str) -> Procedure:
        """The printed procedure ``procedures.<name>``."""
        return self._get("procedures", name)

    def latex(self, name: str) -> str:
        """LaTeX of the printed formula ``exprs.<name>`` as printed (``where`` names kept)."""
        self._get("exprs", name)
        return sympy.latex(self.display[name])

    @property
    def source(self) -> str:
        return f"{self.paper} §{self.section} {self.label}"


@dataclass(frozen=True)
class Transcription:
    """All entries of one paper, from its main file and part files."""

    paper: str
    title: str
    citation: str
    sections: tuple[str, ...]
    files: tuple[str, ...]
    symbols: Mapping[str, sympy.Symbol]
    domains: Mapping[str, str]
    entries: Mapping[str, Entry]

    def entry(self, key: str) -> Entry:
        if key not in self.entries:
            raise TranscriptionError(f"{self.paper}: no transcribed entry {key!r}")
        return self.entries[key]

    def __iter__(self) -> Iterator[Entry]:
        return iter(self.entries.values())

    @property
    def relative_files(self) -> tuple[str, ...]:
        """The files as ``papers/<name>``, independent of where they were loaded from."""
        return tuple(f"papers/{Path(f).name}" for f in self.files)


def _read_toml(path: Path) -> dict:
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise TranscriptionError(f"{path}: cannot read ({exc.strerror or exc})") from None
    try:
        return tomllib.loads(data.decode("utf-8"))
    except UnicodeDecodeError:
        raise TranscriptionError(f"{path}: not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise TranscriptionError(f"{path}: malformed TOML ({exc})") from None


def _declare_symbols(
    where: str, table: object, symbols: dict[str, sympy.Symbol], domains: dict[str, str]
) -> None:
    if not isinstance(table, dict):
        raise TranscriptionError(f"{where}: [symbols] must be a table of name = domain")
    for name, domain in table.items():
        if not isinstance(domain, str) or domain not in DOMAINS:
            raise TranscriptionError(
                f"{where}: symbol {name!r} has domain {domain!r}; expected one of {', '.join(DOMAINS)}"
            )
        try:
            normal = parse_name(name)
        except ExprError as exc:
            raise TranscriptionError(f"{where}: symbol {name!r} is not a name ({exc})") from None
        if normal in domains and domains[normal] != domain:
            raise TranscriptionError(
                f"{where}: symbol {name!r} declared again with domain {domain!r} (was {domains[normal]!r})"
            )
        symbols[normal] = sympy.Symbol(normal)
        domains[normal] = domain


def _parse_entry(
    paper: str, file: str, key: str, data: object, symbols: Mapping[str, sympy.Symbol]
) -> Entry:
    here = f"{file}: entry {key!r}"
    if not isinstance(data, dict):
        raise TranscriptionError(f"{here}: must be a table")
    unknown = set(data) - _ENTRY_KEYS
    if unknown:
        raise TranscriptionError(
            f"{here}: unknown key(s) {', '.join(sorted(unknown))}; allowed: {', '.join(sorted(_ENTRY_KEYS))}"
        )
    for required in ("section", "label", "what"):
        if not isinstance(data.get(required), str) or not data[required].strip():
            raise TranscriptionError(f"{here}: needs a non-empty string {required!r}")

    def table(name: str) -> dict:
        value = data.get(name, {})
        if not isinstance(value, dict):
            raise TranscriptionError(f"{here}: {name!r} must be a table")
        return value

    def parse(where_key: str, text: object, scope: Mapping[str, sympy.Expr]) -> sympy.Expr:
        if not isinstance(text, str):
            raise TranscriptionError(
                f"{here}, {where_key}: formulas are strings, got {type(text).__name__} {text!r}"
            )
        try:
            return parse_expr(text, scope)
        except ExprError as exc:
            raise TranscriptionError(f"{here}, {where_key}: {exc} in {text!r}") from None

    # ``where`` names are kept as symbols for display, substituted for values.
    display_scope: dict[str, sympy.Expr] = dict(symbols)
    where_values: dict[str, sympy.Expr] = {}
    for name, text in table("where").items():
        if name in symbols:
            raise TranscriptionError(f"{here}, where.{name}: shadows the declared symbol {name!r}")
        value = parse(f"where.{name}", text, display_scope).subs(where_values)
        where_values[name] = value
        display_scope[name] = sympy.Symbol(name)

    def value_of(shown: sympy.Expr) -> sympy.Expr:
        return shown.subs(where_values) if where_values else shown

    display: dict[str, sympy.Expr] = {}
    exprs: dict[str, sympy.Expr] = {}
    for name, text in table("exprs").items():
        display[name] = parse(f"exprs.{name}", text, display_scope)
        exprs[name] = value_of(display[name])

    matrices: dict[str, sympy.Matrix] = {}
    for name, rows in table("matrices").items():
        if not (isinstance(rows, list) and rows and all(isinstance(r, list) and r for r in rows)):
            raise TranscriptionError(f"{here}, matrices.{name}: must be a non-empty list of rows")
        if len({len(r) for r in rows}) != 1:
            raise TranscriptionError(f"{here}, matrices.{name}: rows have different lengths")
        matrices[name] = sympy.Matrix(
            [
                [value_of(parse(f"matrices.{name}[{i}][{j}]", t, display_scope)) for j, t in enumerate(r)]
                for i, r in enumerate(rows)
            ]
        )

    numbers: dict[str, PrintedNumber] = {}
    for name, text in table("numbers").items():
        if not isinstance(text, str):
            raise TranscriptionError(
                f"{here}, numbers.{name}: write printed numbers as strings to keep their digits"
            )
        try:
            numbers[name] = PrintedNumber.parse(text)
        except ExprError as exc:
            raise TranscriptionError(f"{here}, numbers.{name}: {exc}, got {text!r}") from None

    given = {n: value_of(parse(f"given.{n}", t, display_scope)) for n, t in table("given").items()}
    flags = {}
    for name, text in table("flags").items():
        if text not in ("0", "1"):
            raise TranscriptionError(f'{here}, flags.{name}: a flag is "0" or "1", got {text!r}')
        flags[name] = text == "1"
    counts = {n: value_of(parse(f"counts.{n}", t, display_scope)) for n, t in table("counts").items()}

    equations: dict[str, sympy.Expr] = {}
    for name, text in table("equations").items():
        if not isinstance(text, str) or text.count("=") != 1 or ":=" in text:
            raise TranscriptionError(f"{here}, equations.{name}: write one equation 'lhs = rhs', got {text!r}")
        lhs, rhs = text.split("=")
        equations[name] = value_of(parse(f"equations.{name} (left side)", lhs, display_scope)) - value_of(
            parse(f"equations.{name} (right side)", rhs, display_scope)
        )

    procedures: dict[str, Procedure] = {}
    for name, spec in table("procedures").items():
        where_key = f"procedures.{name}"
        if not isinstance(spec, dict) or set(spec) - {"inputs", "body"} or "body" not in spec:
            raise TranscriptionError(f"{here}, {where_key}: must be a table with 'inputs' and 'body'")
        inputs = spec.get("inputs", [])
        body = spec["body"]
        if not isinstance(inputs, list) or not all(isinstance(i, str) for i in inputs):
            raise TranscriptionError(f"{here}, {where_key}.inputs: must be a list of names")
        if not isinstance(body, list) or not body or not all(isinstance(s, str) for s in body):
            raise TranscriptionError(f"{here}, {where_key}.body: must be a non-empty list of statements")
        for name_in in inputs:
            if name_in not in symbols:
                raise TranscriptionError(f"{here}, {where_key}.inputs: {name_in!r} is not a declared symbol")
        procedure = Procedure(name, tuple(inputs), tuple(body))
        scope: dict[str, sympy.Expr] = dict(symbols)
        scope.update(where_values)
        for k, statement in enumerate(body):
            try:
                target, value = parse_assignment(statement, scope)
            except ExprError as exc:
                raise TranscriptionError(f"{here}, {where_key}.body[{k}]: {exc} in {statement!r}") from None
            scope[target] = value
        procedures[name] = procedure

    return Entry(
        paper=paper,
        key=key,
        file=file,
        section=data["section"].strip(),
        label=data["label"].strip(),
        what=data["what"].strip(),
        note=str(data.get("note", "")).strip(),
        where=where_values,
        exprs=exprs,
        matrices=matrices,
        numbers=numbers,
        given=given,
        counts=counts,
        equations=equations,
        procedures=procedures,
        display=display,
        raw=dict(data),
        flags=flags,
    )


def load_paper(papers_dir: Path | str, paper: str) -> Transcription:
    """Load and validate the transcription of ``paper`` (e.g. ``"BB83"``).

    Args:
        papers_dir: the folder holding ``<paper>.toml`` and its part files.
        paper: the paper's short id.

    Returns:
        The parsed transcription.

    Raises:
        TranscriptionError: naming the file, entry, key and offending text.
    """
    papers_dir = Path(papers_dir)
    stem = paper.lower()
    main = papers_dir / f"{stem}.toml"
    if not main.is_file():
        raise TranscriptionError(f"{main}: missing transcription of {paper}")
    parts = sorted(p for p in papers_dir.glob(f"{stem}.*.toml") if p.is_file())

    symbols: dict[str, sympy.Symbol] = {}
    domains: dict[str, str] = {}
    raw_entries: list[tuple[str, str, object]] = []
    title = citation = ""
    sections: tuple[str, ...] = ()
    for path in [main, *parts]:
        data = _read_toml(path)
        file = str(path)
        unknown = set(data) - {"paper", "symbols", "entry"}
        if unknown:
            raise TranscriptionError(f"{file}: unknown table(s) {', '.join(sorted(unknown))}")
        if path == main:
            meta = data.get("paper")
            if not isinstance(meta, dict) or meta.get("id") != paper:
                raise TranscriptionError(f"{file}: needs a [paper] table with id = {paper!r}")
            title = str(meta.get("title", ""))
            citation = str(meta.get("citation", ""))
            sections = meta.get("sections", [])
            if not isinstance(sections, list) or not all(isinstance(x, str) for x in sections):
                raise TranscriptionError(f"{file}: [paper] sections must be a list of section names in paper order")
            sections = tuple(sections)
        elif "paper" in data:
            raise TranscriptionError(f"{file}: only the main file {main.name} has a [paper] table")
        _declare_symbols(file, data.get("symbols", {}), symbols, domains)
        entries = data.get("entry", {})
        if not isinstance(entries, dict):
            raise TranscriptionError(f"{file}: [entry] must hold tables [entry.<key>]")
        raw_entries.extend((file, key, value) for key, value in entries.items())

    parsed: dict[str, Entry] = {}
    for file, key, value in raw_entries:
        if key in parsed:
            raise TranscriptionError(f"{file}: entry {key!r} is already transcribed in {parsed[key].file}")
        parsed[key] = _parse_entry(paper, file, key, value, symbols)
    return Transcription(
        paper=paper,
        title=title,
        citation=citation,
        sections=sections,
        files=tuple(str(p) for p in [main, *parts]),
        symbols=symbols,
        domains=domains,
        entries=parsed,
    )
