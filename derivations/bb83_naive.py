"""BB83 §6: the naive scheme, distinct alpha1, alpha2 inserted directly into the
G2 constraints at every joint (E34), the kept normalisation (E36), and the
solved basis segments (E37).

The system is generated as program P6 does: :func:`basis_system` with five
different :class:`JointRule` s, left to right for the joints ``u_{i-2}..u_{i+2}``
(P6's ``m2, m1, cc, p1, p2``; ``b_1`` is the leftmost piece), plus the
normalisation, and solved exactly by fraction-field LU (``DomainMatrix``) over
``QQ(alpha1[-1..2], alpha2[-1..2])``. Comparisons are made in the field
``QQ(u, alphas)``, where equality of normalised fractions is an exact identity.

E37 writes the segments with auxiliary ``t1, t2, t3`` and ``delta``; only their
ratios matter (a common factor cancels against ``delta``). The derived
``(t1, t2, t3, delta)`` are obtained, up to one common factor, by solving the
linear system "printed structure of each ``b_r`` with unknown ``t``'s equals the
derived ``b_r``"; the printed definitions of ``t1, t2`` must then be a common
multiple of the solved ones, and the printed ``t3`` and ``delta`` formulas must
reproduce the solved values from them. This attributes a discrepancy to the
entry that causes it.
"""

from __future__ import annotations

from functools import lru_cache

import sympy
from sympy.polys.matrices import DomainMatrix

from betaverify.claims import claim, erratum, holds, refuted
from betaverify.claims.expr import parse_expr
from betaverify.symbolic import SEGMENT_NAMES, SEGMENTS, JointRule, basis_system, find_witness, format_point
from betaverify.symbolic.equations import NORMALISATION, end_values, joint_equations, linear_form, multiple_of

u = sympy.Symbol("u")
JOINTS = (-2, -1, 0, 1, 2)
A1 = {k: sympy.Symbol(f"alpha1[{k}]") for k in JOINTS}
A2 = {k: sympy.Symbol(f"alpha2[{k}]") for k in JOINTS}
T_NAMES = ("t1", "t2", "t3", "delta")


def naive_rules() -> list[JointRule]:
    """The joint rules of B_i, left to right: alpha1[k], alpha2[k] at u_{i+k}."""
    return [JointRule(A1[k], A2[k]) for k in JOINTS]


@lru_cache(maxsize=None)
def naive_coefficients():
    """``(K, {(r, g): c})``: the coefficient of ``u^g`` in ``b_r`` as an element of
    the fraction field ``K = QQ(alphas)``, from the E34 system plus normalisation."""
    system = basis_system(naive_rules())
    a, rhs = system.domain_matrix()
    if a.rank() != 16:
        raise ValueError("the naive-scheme system is not uniquely solvable")
    x = a.lu_solve(rhs).to_list()
    return a.domain, {key: x[k][0] for k, key in enumerate(system.unknowns)}


@lru_cache(maxsize=None)
def field_with_u():
    """``QQ(u, alphas)`` and the derived ``b_r`` in it."""
    k0, coeffs = naive_coefficients()
    ku = sympy.QQ.frac_field(u, *k0.symbols)
    gu = ku.convert(u)
    segments = {r: sum((ku.convert_from(coeffs[(r, g)], k0) * gu**g for g in range(4)), ku.zero) for r in SEGMENTS}
    return ku, segments


def derived_segments() -> dict[int, sympy.Expr]:
    """The derived naive-scheme segments as SymPy expressions."""
    ku, segments = field_with_u()
    return {r: ku.to_sympy(b) for r, b in segments.items()}


def generated_equations() -> list[tuple[str, sympy.Expr]]:
    """The 15 joint equations in the ``b[r,k,x]`` symbols from the five naive rules."""
    return joint_equations(naive_rules())


@claim("BB83:E34", section="6", label="E34", uses=["E34"],
       title="the printed constraint system of the naive scheme is E13-E15 applied with each joint's own alphas")
def e34(ctx):
    entry = ctx.entry("E34")
    printed = dict(entry.equations)
    generated = dict(generated_equations())
    matched, unmatched = {}, []
    free = dict(generated)
    for name in sorted(printed):
        hit = next(((g, lam) for g, eq in free.items() if (lam := multiple_of(printed[name], eq, ctx.domains())) is not None), None)
        if hit is None:
            unmatched.append(name)
        else:
            matched[name] = hit
            del free[hit[0]]
    count_ok = entry.count("equations") == len(printed) == 15
    if not unmatched and not free and count_ok:
        return holds(
            "each printed equation matched to one generated from JointRule(alpha1[k], alpha2[k]) at its joint "
            "(equal up to a nonzero factor as linear forms in the b[r,k,x] symbols)",
            "E34: the 15 printed equations are the G2 rule applied with the alphas of each joint",
            printed={n: sympy.latex(sympy.Eq(e, 0)) for n, e in sorted(printed.items())},
            evidence={"factors": ", ".join(f"{p}~{g}: {sympy.latex(lam)}" for p, (g, lam) in sorted(matched.items()))},
        )
    witness = {}
    for name in unmatched:
        same_place = generated.get(name)
        if same_place is None:
            witness[name] = "no generated equation of that label"
            continue
        # A point of the b symbols and alphas where the printed and generated rows differ.
        point = find_witness(printed[name], same_place, ctx.domains())
        witness[name] = (
            rf"{format_point(point)}:\ \text{{printed}} = {sympy.latex(printed[name].subs(point))},\ "
            rf"\text{{generated}} = {sympy.latex(same_place.subs(point))}"
            if point else r"\text{differs as a linear form}"
        )
    return erratum(
        "printed equations compared with the generated ones as linear forms (up to a nonzero factor)",
        f"E34: printed {', '.join(unmatched) or 'count'} not the G2 rule at its joint",
        correction={g: sympy.latex(sympy.Eq(e, 0)) for g, e in sorted(free.items())} or {"count": "15"},
        witness=witness or {"count": str(len(printed))},
        printed={n: sympy.latex(sympy.Eq(e, 0)) for n, e in sorted(printed.items())},
    )


@claim("BB83:E36", section="6", label="E36", uses=["E36"],
       title="the kept normalisation E36 is the generated normalisation modulo the joint equations")
def e36(ctx):
    printed = ctx.entry("E36").equation("norm")
    generated = NORMALISATION
    rows = [linear_form(e) for _, e in generated_equations()]
    domain = sympy.QQ.frac_field(*A1.values(), *A2.values())

    def rank(extra):
        return DomainMatrix.from_Matrix(sympy.Matrix(rows + extra)).convert_to(domain).rank()

    base = rank([])
    if rank([linear_form(printed - generated)]) == base:
        return holds(
            "rank test over QQ(alphas): printed minus generated normalisation lies in the span of the 15 joint rows",
            "E36 equals b_1(0) + b_0(0) + b_-1(0) + b_-2(0) = 1 given the joint equations (b_1(0) = 0)",
            printed={"norm": sympy.latex(sympy.Eq(printed, 0))},
            derived={"normalisation": sympy.latex(sympy.Eq(generated, 0))},
            evidence={"rank": f"{base} with and without the printed minus generated row"},
        )
    # The b-values of the generated solution violate the printed normalisation.
    values = end_values(derived_segments())
    residual = sympy.cancel(printed.subs(values))
    point = find_witness(residual, sympy.Integer(0), ctx.domains())
    return erratum(
        "rank test over QQ(alphas), residual on the generated solution",
        "E36 is not the normalisation modulo the joint equations",
        correction={"norm": sympy.latex(sympy.Eq(generated, 0))},
        witness={"residual": f"{format_point(point)}: {sympy.latex(residual.subs(point))}" if point else sympy.latex(residual)},
    )


def _printed_definitions(ctx, entry):
    """The printed ``t3`` and ``delta`` formulas in terms of the symbols t1, t2, t3."""
    scope = dict(ctx.transcription.symbols)
    scope.update({n: sympy.Symbol(n) for n in T_NAMES})
    return {n: parse_expr(entry.raw["where"][n], scope) for n in ("t3", "delta")}


def _solve_ts(entry, names):
    """Solve the printed structure of the segments ``names`` for ``(t1, t2, t3, delta)``
    up to a common factor; ``None`` unless the solution is unique up to scale."""
    k0, coeffs = naive_coefficients()
    ts = [sympy.Symbol(n) for n in T_NAMES]
    rows = []
    for name in names:
        r = next(r for r, n in SEGMENT_NAMES.items() if n == name)
        structure = sympy.expand(sympy.cancel(entry.display[name] * ts[3]))
        for g in range(4):
            row = []
            for t in ts[:3]:
                c = sympy.Poly(sympy.cancel(sympy.diff(structure, t)), u).coeff_monomial(u**g) if structure.has(t) else 0
                element = _element(k0, c)
                if element is None:  # a symbol no joint of the segment has: no solution of this structure
                    return None
                row.append(element)
            row.append(-coeffs[(r, g)])
            rest = sympy.expand(structure - sum(sympy.diff(structure, t) * t for t in ts[:3]))
            if rest != 0:
                return None
            rows.append(row)
    null = DomainMatrix(rows, (len(rows), 4), k0).nullspace()
    if null.shape[0] != 1:
        return None
    vector = null.to_list()[0]
    if vector[3] == 0:
        return None
    # Scale so that delta is the least common denominator of the derived coefficients.
    common = k0.one
    for c in coeffs.values():
        common = common * k0.convert(c.denom.as_expr()) / k0.convert(sympy.gcd(common.numer.as_expr(), c.denom.as_expr()))
    return [v * common / vector[3] for v in vector]


_DECISIONS: dict = {}


def decide_e37(ctx, entry):
    """Cached :func:`_decide_e37` (E37 and E37-delta share it)."""
    key = repr(sorted((k, str(v)) for k, v in entry.raw.items()))
    if key not in _DECISIONS:
        _DECISIONS[key] = _decide_e37(ctx, entry)
    return _DECISIONS[key]


def _element(field, expr):
    """``expr`` as an element of ``field``, or ``None`` when it keeps a symbol the field
    lacks: a printed part with a symbol no joint of the segment has differs from every
    derived part."""
    for form in (expr, sympy.cancel(expr)):
        try:
            return field.from_sympy(form)
        except ValueError:
            continue
    return None


def _decide_e37(ctx, entry):
    """Parts of E37 that are wrong, with corrections and witnesses, and the solved t's."""
    k0, _ = naive_coefficients()
    ku, segments = field_with_u()
    names = [SEGMENT_NAMES[r] for r in SEGMENTS]
    wrong_b = [SEGMENT_NAMES[r] for r in SEGMENTS if _element(ku, entry.expr(SEGMENT_NAMES[r])) != segments[r]]
    solved = _solve_ts(entry, names)
    structure_wrong = []
    if solved is None:
        for drop in names:
            solved = _solve_ts(entry, [n for n in names if n != drop])
            if solved is not None:
                structure_wrong = [drop]
                break
    report = {"wrong": {}, "solved": None, "scale": None}
    for name in structure_wrong:
        r = next(r for r, n in SEGMENT_NAMES.items() if n == name)
        report["wrong"][name] = ku.to_sympy(segments[r])
    if solved is None:
        for name in wrong_b:
            r = next(r for r, n in SEGMENT_NAMES.items() if n == name)
            report["wrong"][name] = ku.to_sympy(segments[r])
        return report
    printed_t = {n: _element(k0, entry.where[n]) for n in ("t1", "t2")}
    ratios = {n: None if printed_t[n] is None else printed_t[n] / solved[k] for k, n in enumerate(("t1", "t2"))}
    constant = [n for n, q in ratios.items() if q is not None and q.numer.is_ground and q.denom.is_ground]
    # The printed scale: a constant ratio (t1's first), else t1's or t2's, else the solved one.
    scale = ([ratios[n] for n in constant] + [q for q in ratios.values() if q is not None] + [k0.one])[0]
    report["scale"], report["solved"] = scale, {n: scale * solved[k] for k, n in enumerate(T_NAMES)}
    for n in ("t1", "t2"):
        if ratios[n] != scale:
            report["wrong"][n] = k0.to_sympy(report["solved"][n])
    definitions = _printed_definitions(ctx, entry)
    subs = {sympy.Symbol(n): k0.to_sympy(report["solved"][n]) for n in ("t1", "t2", "t3")}
    for n in ("t3", "delta"):
        if _element(k0, sympy.cancel(definitions[n].subs(subs))) != report["solved"][n]:
            report["wrong"][n] = k0.to_sympy(report["solved"][n])
    if not report["wrong"] and wrong_b:
        for name in wrong_b:
            r = next(r for r, n in SEGMENT_NAMES.items() if n == name)
            report["wrong"][name] = ku.to_sympy(segments[r])
    return report


def _witness_for(ctx, entry, name, corrected):
    printed = entry.where[name] if name in T_NAMES else entry.expr(name)
    point = find_witness(printed, corrected, ctx.domains(), limit=400)
    if point is None:
        return r"\text{differs as a rational function}"
    return (rf"{format_point(point)}:\ \text{{printed}} = {sympy.latex(sympy.cancel(printed.subs(point)))},\ "
            rf"\text{{derived}} = {sympy.latex(sympy.cancel(corrected.subs(point)))}")


@claim("BB83:E37", section="6", label="E37", uses=["E37"],
       title="the printed naive-scheme segments (with t1, t2, t3) solve E34 with the normalisation E36")
def e37(ctx):
    entry = ctx.entry("E37")
    report = decide_e37(ctx, entry)
    # delta too: the segments are printed over it, so a wrong delta makes them wrong (E37-delta says which delta)
    parts = [n for n in ("b1", "b0", "bm1", "bm2", "t1", "t2", "t3", "delta") if n in report["wrong"]]
    method = ("E34 generated from five JointRule's (alpha1[k], alpha2[k]) plus normalisation, solved by fraction-field LU "
              "over QQ(alphas); segments compared as elements of QQ(u, alphas); t1, t2, t3, delta solved from the printed "
              "structure up to a common factor")
    if not parts:
        scale = report["scale"]
        return holds(
            method,
            "E37: all four segments agree exactly with the solution of E34 + E36; printed t1, t2 are a common multiple "
            f"({sympy.latex(scale.as_expr()) if scale is not None and scale.numer.is_ground else 'see evidence'}) of the solved ones; t3 and delta follow",
            printed={n: entry.latex(n) for n in ("b1", "b0", "bm1", "bm2")},
            derived={SEGMENT_NAMES[r]: sympy.factor(b) for r, b in derived_segments().items()},
            evidence={"common factor of printed over solved (t1, t2, t3, delta)": sympy.latex(scale.as_expr()) if scale is not None else ""},
        )
    return erratum(
        method,
        f"E37: printed {', '.join(parts)} {'differs' if len(parts) == 1 else 'differ'} from the derivation",
        correction={n: report["wrong"][n] for n in parts},
        witness={n: _witness_for(ctx, entry, n, report["wrong"][n]) for n in parts},
        printed={n: entry.latex(n) for n in ("b1", "b0", "bm1", "bm2")},
    )


@claim("BB83:E37-delta", section="6", label="E37 (delta)", uses=["E37"],
       title="delta of E37, the sum of the constant terms of b0, b-1, b-2, is the common denominator (normalisation holds)")
def e37_delta(ctx):
    entry = ctx.entry("E37")
    report = decide_e37(ctx, entry)
    k0, _ = naive_coefficients()
    total = sympy.cancel(sum(entry.expr(n).subs(u, 0) for n in ("b0", "bm1", "bm2")))
    if "delta" not in report["wrong"] and report["solved"] is not None and total == 1:
        return holds(
            "delta solved (with t1, t2, t3) from the printed structure against the derived segments, compared with the "
            "printed delta formula; printed b0(0) + b-1(0) + b-2(0) cancelled exactly",
            "delta is the common denominator of the derived segments in the printed scaling, and b0(0) + b-1(0) + b-2(0) = 1",
            derived={"delta": sympy.factor(k0.to_sympy(report["solved"]["delta"]))},
        )
    if report["solved"] is None:
        return refuted("printed structure of E37 against the derived segments",
                       "no choice of t1, t2, t3, delta makes the printed segments the derived ones",
                       witness={"normalisation b0(0)+b-1(0)+b-2(0)": sympy.latex(total)})
    corrected = k0.to_sympy(report["solved"]["delta"])
    return erratum(
        "delta solved from the printed structure against the derived segments",
        "the printed delta is not the common denominator of the derived segments",
        correction={"delta": corrected},
        witness={"delta": _witness_for(ctx, entry, "delta", corrected),
                 "b0(0)+b-1(0)+b-2(0) (printed)": sympy.latex(sympy.factor(total)) if total != 1 else "1"},
    )
