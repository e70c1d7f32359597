"""Verdicts from exact comparisons, for the checks of ``proofs/`` and ``derivations/``.

Above both :mod:`betaverify.symbolic` (exact mathematics, which knows nothing of verdicts)
and :mod:`betaverify.claims` (the claim model): it turns an exact part-by-part comparison of
printed and derived formulas into an :class:`~betaverify.claims.model.Outcome`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import sympy

from .claims.model import Outcome, erratum, holds
from .symbolic.identity import display_form, is_zero, part_witness

__all__ = ["compare_forms"]


def compare_forms(
    printed: Mapping[str, sympy.Expr],
    derived: Mapping[str, sympy.Expr],
    *,
    domains: Mapping[str, str],
    method: str,
    what: str,
    printed_latex: Mapping[str, str] | None = None,
    avoid: Sequence[sympy.Expr] = (),
) -> Outcome:
    """Decide "printed = derived" part by part.

    Args:
        printed: the printed parts, by name (e.g. ``b1``, ``b0``, ...).
        derived: the derived parts, with the same names.
        domains: symbol domains, for witnesses.
        method: how the derived forms were obtained and compared.
        what: a few words naming the formulas, for the summary.
        printed_latex: LaTeX of the printed parts as printed (defaults to the
            LaTeX of ``printed``).
        avoid: expressions that must not vanish at a witness.

    Returns:
        ``holds`` when every part agrees identically; otherwise ``erratum``
        with the derived forms of the wrong parts as the correction and one
        exact witness per wrong part.
    """
    if set(printed) != set(derived):
        raise ValueError(f"parts differ: printed {sorted(printed)} vs derived {sorted(derived)}")
    shown = {n: (printed_latex or {}).get(n) or sympy.latex(printed[n]) for n in printed}
    wrong = [n for n in printed if not is_zero(sympy.sympify(printed[n]) - derived[n])]
    derived_items = {n: display_form(derived[n]) for n in printed}
    if not wrong:
        return holds(
            method,
            f"{what}: all {len(printed)} parts agree exactly with the derivation",
            printed=shown,
            derived=derived_items,
        )
    witness = {n: part_witness(printed[n], derived[n], domains, avoid) for n in wrong}
    return erratum(
        method,
        f"{what}: printed {', '.join(wrong)} {'differs' if len(wrong) == 1 else 'differ'} from the derivation",
        printed=shown,
        derived=derived_items,
        correction={n: display_form(derived[n]) for n in wrong},
        witness=witness,
    )
