r"""Names of indexed symbols as the reports print them.

The derivations name an indexed quantity by its index: ``Vx-1`` (the x coordinate of the
vertex ``V_{-1}``), ``alpha1[-1]`` (``alpha_1`` at joint ``-1``), ``b[-1,1,0]``, ``V[0]_x``.
The checks match on these names, so they stay; but SymPy prints them as they are
(``- Vx-1 + \frac{2 Vx-2}{3}``, ``alpha1[-1]^{2}``), which reads as arithmetic, or a name
in brackets, not as a symbol with a subscript. Here each such name gets

a LaTeX name with the index as a subscript, after the base's own subscript (sympy's
``alpha1`` is ``\alpha_{1}``) and a coordinate (``Vx``, ``V[k]_x``):
``Vx-1`` -> ``V_{x,-1}``, ``Vx0`` -> ``V_{x,0}``, ``V[0]_x`` -> ``V_{x,0}``,
``alpha1[-1]`` -> ``\alpha_{1,-1}``, ``b[-1,1,0]`` -> ``b_{-1,1,0}``, ``VV[-1,2]`` ->
``VV_{-1,2}``.

The index is printed as the name has it. A name does not say whether its index counts from
a generic ``i`` (``Vx<k>`` is ``V_{i+k}`` in ``derivations/bb83_systems.py``) or from the
first vertex (``Vx<k>`` is ``V_k`` in ``proofs/bb83_locality.py``), so adding an ``i`` would be
wrong for some claims.

The outcomes hold LaTeX that a derivation printed with ``sympy.latex`` long before a
report is written, and their text is locked by digest (``reports/claims.json``), so the
reports and ``betaverify show`` rename in that text (:func:`rename_in_latex`,
:func:`rename_in_item`).
"""

from __future__ import annotations

import re
from collections.abc import Iterator

import sympy

from .model import is_markdown, split_inline_math

__all__ = ["indexed_names_in_latex", "rename_in_item", "rename_in_latex", "symbol_latex"]

#: ``base[i,j,...]`` with an optional ``_suffix``: ``alpha1[-1]``, ``b[-1,1,0]``, ``V[0]_x``.
_BRACKETED = re.compile(r"(?P<base>[A-Za-z][A-Za-z0-9]*)\[(?P<index>-?(?:\d+|[a-z])(?:,-?(?:\d+|[a-z]))*)\]"
                        r"(?:_(?P<suffix>[A-Za-z0-9]+))?")
#: ``base<k>`` with a signed integer: ``Vx-1``, ``Vx0`` (the base ends in a letter).
_NUMBERED = re.compile(r"(?P<base>[A-Za-z](?:[A-Za-z0-9]*[A-Za-z])?)(?P<index>-?\d+)")
#: A point's coordinate: ``Vx`` is the x coordinate of ``V``.
_COORDINATE = re.compile(r"(?P<point>[A-Z])(?P<axis>[xyz])")
#: A base as sympy prints it with one subscript (``\alpha_{1}`` for ``alpha1``).
_SUBSCRIPTED = re.compile(r"(?P<head>.+?)_\{(?P<sub>[^{}]*)\}")


def _parts(name: str) -> tuple[str, list[str], list[str]] | None:
    """``(base, subscripts before the index, index)`` of an indexed name, else None."""
    if m := _BRACKETED.fullmatch(name):
        return m["base"], [m["suffix"]] if m["suffix"] else [], m["index"].split(",")
    if (m := _NUMBERED.fullmatch(name)) and (m["index"].startswith("-") or _COORDINATE.fullmatch(m["base"])):
        # ``x0`` and ``beta1`` are sympy's own x_0 and beta_1; only a signed index (which sympy
        # prints as it is) or a coordinate (``Vx0``, read as V sub x sub 0) needs a name here.
        return m["base"], [], [m["index"]]
    return None


def symbol_latex(name: str) -> str:
    r"""LaTeX of a symbol name: an indexed name with its index as a subscript
    (``Vx-1`` -> ``V_{x,-1}``, ``alpha1[-1]`` -> ``\alpha_{1,-1}``), any other as sympy prints it."""
    parts = _parts(name)
    if parts is None:
        return sympy.latex(sympy.Symbol(name))
    base, before, index = parts
    if m := _COORDINATE.fullmatch(base):
        head, own = m["point"], [m["axis"]]
    else:
        shown = sympy.latex(sympy.Symbol(base))
        m = _SUBSCRIPTED.fullmatch(shown)
        head, own = (m["head"], [m["sub"]]) if m and "^" not in shown else (shown, [])
    return f"{head}_{{{','.join(own + before + index)}}}"


# -- names in LaTeX that sympy has already printed ------------------------------------------

#: A group whose content is words or a macro's argument, not symbols.
_TEXT_GROUP = re.compile(r"\\(?:text|mathrm|operatorname|textrm|mbox|begin|end)\s*\{[^{}]*\}")
#: The names of :data:`_BRACKETED` and :data:`_NUMBERED` as sympy prints them: a bracketed name
#: as it is with its suffix in braces (``V[0]_{x}``), a signed one as it is (``Vx-1``), a
#: coordinate with sympy's subscript (``Vx_{0}``). Not inside a macro name or a longer name.
_PRINTED = re.compile(
    r"(?<![\\A-Za-z0-9])(?:"
    r"(?P<bracketed>[A-Za-z][A-Za-z0-9]*\[-?(?:\d+|[a-z])(?:,-?(?:\d+|[a-z]))*\])(?:_\{(?P<suffix>[A-Za-z0-9]+)\})?"
    r"|(?P<signed>[A-Za-z][A-Za-z0-9]*[A-Za-z]-\d+)"
    r"|(?P<coordinate>[A-Z][xyz])_\{(?P<k>\d+)\}"
    r")(?![A-Za-z0-9\[])"
)


def _printed_names(latex_text: str) -> Iterator[tuple[re.Match, str]]:
    """Each indexed name in ``latex_text`` with the symbol name it was printed from, outside
    text groups. A signed name (``Vx-1``) counts only where sympy would put it: not in a
    subscript or superscript (``u_{i-1}`` is written by hand, not a symbol ``i-1``) and not
    right after a digit, ``}`` or ``)`` (sympy spaces its operators, so ``2)ab-1`` is
    arithmetic written by hand)."""
    hidden = _TEXT_GROUP.sub(lambda m: " " * len(m.group()), latex_text)
    in_script = _in_script(hidden)
    for m in _PRINTED.finditer(hidden):
        if m["bracketed"]:
            yield m, m["bracketed"] + (f"_{m['suffix']}" if m["suffix"] else "")
        elif m["signed"]:
            before = hidden[m.start() - 1] if m.start() else " "
            if not in_script[m.start()] and not (before.isdigit() or before in "})"):
                yield m, m["signed"]
        else:
            yield m, f"{m['coordinate']}{m['k']}"


def _in_script(latex_text: str) -> list[bool]:
    """For each position of ``latex_text``, whether it lies in the braced argument of ``_`` or ``^``."""
    depth, opened, out = 0, [], []
    for k, ch in enumerate(latex_text):
        if ch == "{":
            script = k > 0 and latex_text[k - 1] in "_^"
            opened.append(script)
            depth += script
        out.append(depth > 0)
        if ch == "}" and opened:
            depth -= opened.pop()
    return out


def indexed_names_in_latex(latex_text: str) -> list[str]:
    """The indexed symbol names (:func:`symbol_latex` renames them) that sympy printed in
    ``latex_text``, in order."""
    return [name for _, name in _printed_names(latex_text)]


def rename_in_latex(latex_text: str) -> str:
    r"""``latex_text`` (sympy's LaTeX, or LaTeX written around it) with every indexed symbol
    name as :func:`symbol_latex` prints it: ``- Vx-1 + \frac{2 Vx_{0}}{3}`` ->
    ``- V_{x,-1} + \frac{2 V_{x,0}}{3}``."""
    out, last = [], 0
    for m, name in _printed_names(latex_text):
        out += [latex_text[last:m.start()], symbol_latex(name)]
        last = m.end()
    return "".join(out) + latex_text[last:]


def rename_in_item(item: str) -> str:
    """An outcome's item as :func:`rename_in_latex` renames it: the whole item when it is
    LaTeX, only its ``$...$`` spans when it is Markdown prose around formulas."""
    if not is_markdown(item):
        return rename_in_latex(item)
    return "$".join(rename_in_latex(part) if k % 2 else part for k, part in enumerate(split_inline_math(item)))
