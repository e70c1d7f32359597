"""BD85, evaluation of the basis functions: compute_c and compute_b executed
exactly and compared with the derived Beta2 basis, their printed operation count
against a count of the statements as written, and the "roughly 50 percent"
comparison with the general Beta-spline costs of BB83 §5.6.

"Roughly P percent for small p" is read at P's printed precision: its unit is
the place of the last significant digit (``50``: one significant digit, unit
10; ``51``: unit 1; ``50.5``: unit 0.1). Both ratios, BD85's cost over the
general cost for multiplications+divisions and for additions+subtractions,
must at p = 0 (one parameter value per segment) round to P at that precision,
i.e. lie in [P - unit/2, P + unit/2) percent (50: [45, 55); 51: [50.5, 51.5)),
and at p = 1 lie within one unit of P (50: [40, 60]).
The general cost of tabulating only the basis at r = p + 1 values is taken from
BB83's segment figures minus its vertex-combination cost (4d mult, 3d add per
point); the 2D and 3D figures must give the same basis cost (checked).
"""

import sympy

from betaverify.claims import claim, erratum, holds, refuted, undecided
from betaverify.claims.transcription import PrintedNumber
from betaverify.symbolic import SEGMENTS, beta2_basis, compare_forms, find_witness, format_point, is_zero
from betaverify.symbolic.opcount import count_procedure

u, beta2, p, r, d = sympy.symbols("u beta2 p r d")
SMALL_P = (0, 1)


def percent_bands(printed: str) -> dict[int, tuple[sympy.Rational, sympy.Rational, bool]]:
    """``{p: (low, high, high included)}``, in percent, for "roughly ``printed`` percent".

    With ``unit`` the place of the last significant digit of ``printed`` (an
    integer's trailing zeros are not significant): p = 0 must round to the
    printed value, ``[P - unit/2, P + unit/2)``; p = 1 be within one unit, ``[P - unit, P + unit]``.
    """
    number = PrintedNumber.parse(printed)
    body = number.text.lstrip("+-")
    if number.decimals:
        unit = sympy.Rational(1, 10**number.decimals)
    else:
        significant = body.lstrip("0").rstrip("0")
        unit = sympy.Integer(10) ** (len(body.lstrip("0")) - len(significant)) if significant else sympy.Integer(1)
    value = number.value
    return {0: (value - unit / 2, value + unit / 2, False), 1: (value - unit, value + unit, True)}


def _in_band(percent: sympy.Rational, band: tuple[sympy.Rational, sympy.Rational, bool]) -> bool:
    low, high, closed = band
    return low <= percent and (percent <= high if closed else percent < high)


def derived_coefficients() -> dict[str, sympy.Expr]:
    """``c[r,g]`` = coefficient of ``u^g`` in the derived ``b_r``."""
    basis = beta2_basis()
    return {f"c[{s},{g}]": sympy.factor(sympy.Poly(basis[s], u).coeff_monomial(u**g)) for s in SEGMENTS for g in range(4)}


@claim("BD85:compute_c", section="Evaluation of the basis functions", label="compute_c", uses=["compute_c"],
       title="compute_c yields the basis coefficients compute_b reads")
def compute_c(ctx):
    out = ctx.entry("compute_c").procedure("compute_c").run({"beta2": beta2})
    outputs = {n: val for n, val in out.items() if n.startswith("c[")}
    derived = derived_coefficients()
    unknown = [n for n in outputs if n not in derived]
    if unknown:
        raise ValueError(f"compute_c assigns {unknown}, which are not basis coefficients c[r,g]")
    outcome = compare_forms(outputs, {n: derived[n] for n in outputs}, domains={"beta2": "nonnegative"},
                            method="procedure executed exactly; each assigned c[r,g] compared with the coefficient of "
                            "u^g in b_r of the G2 system with beta1 = 1", what="compute_c", avoid=[beta2 + 12])
    from dataclasses import replace
    skipped = ", ".join(f"{n} = {sympy.latex(v)}" for n, v in derived.items() if n not in outputs)
    return replace(outcome, evidence=outcome.evidence + (("coefficients not computed (derived values)", f"${skipped}$"),))


@claim("BD85:compute_b", section="Evaluation of the basis functions", label="compute_b", uses=["compute_b"],
       title="compute_b evaluates b_-2, b_-1, b_1 by Horner's rule and b_0 as 1 minus the others")
def compute_b(ctx):
    proc = ctx.entry("compute_b").procedure("compute_b")
    coefficients = derived_coefficients()
    out = proc.run({"u": u, **{n: coefficients[n] for n in proc.inputs if n.startswith("c[")}})
    basis = beta2_basis()
    names = [f"b[{s}]" for s in SEGMENTS]
    return compare_forms({n: out[n] for n in names}, {f"b[{s}]": basis[s] for s in SEGMENTS},
                         domains={"beta2": "nonnegative", "u": "real"},
                         method="procedure executed exactly with the derived coefficients as inputs (b_0 relies on "
                         "the unity of the sum); outputs compared with the derived basis", what="compute_b",
                         avoid=[beta2 + 12])


def algorithm_count(ctx):
    c = count_procedure(ctx.entry("compute_c").procedure("compute_c").body)
    b = count_procedure(ctx.entry("compute_b").procedure("compute_b").body)
    return c, b, c + b * (p + 1)


@claim("BD85:evaluation-count", section="Evaluation of the basis functions", label="evaluation-count",
       uses=["evaluation-count", "compute_c", "compute_b"],
       title="compute_c once and compute_b at p + 1 points cost 4 + 6(p+1) add/sub, 5 + 8(p+1) mult, 1 div")
def evaluation_count(ctx):
    entry = ctx.entry("evaluation-count")
    c, b, total = algorithm_count(ctx)
    printed = {n: entry.count(n) for n in ("adds", "mults", "divs")}
    derived = total.as_dict()
    wrong = [n for n in printed if not is_zero(printed[n] - derived[n])]
    method = ("statements counted as written by betaverify.symbolic.opcount (one per + - * /, x^3 = 2 mults, "
              "constants folded, copies free); compute_c once plus compute_b p + 1 times")
    evidence = {"compute_c": c.markdown(), "compute_b (one u)": b.markdown()}
    if not wrong:
        return holds(method, "evaluation count: adds, mults and divs agree with the counted procedures",
                     printed=printed, derived=derived, evidence=evidence)
    witness = {}
    for n in wrong:
        point = find_witness(printed[n], derived[n], {"p": "natural"})
        witness[n] = format_point(point) if point else r"\text{differs}"
    return erratum(method, f"evaluation count: printed {', '.join(wrong)} differ from the count", printed=printed,
                   derived=derived, correction={n: derived[n] for n in wrong}, witness=witness, evidence=evidence)


@claim("BD85:cost-50-percent", section="Evaluation of the basis functions", label="cost-50-percent",
       uses=["cost-50-percent", "evaluation-count", "BB83-5-6"],
       title="for small p the Beta2 evaluation costs roughly 50 percent of the general Beta-spline evaluation")
def cost_50(ctx):
    ours = ctx.entry("evaluation-count")
    bb = ctx.entry("BB83-5-6")
    entry = ctx.entry("cost-50-percent")
    printed = entry.raw["given"]["percent"]
    bands = percent_bands(printed)
    # general basis-only tabulation at r points: segment figure minus the vertex combination, in 2D and 3D
    basis_md = {dim: sympy.expand(bb.count(f"seg{dim}d_multdiv") - bb.count("point_mults").subs(d, dim) * r) for dim in (2, 3)}
    basis_as = {dim: sympy.expand(bb.count(f"seg{dim}d_addsub") - bb.count("point_adds").subs(d, dim) * r) for dim in (2, 3)}
    consistent = is_zero(basis_md[2] - basis_md[3]) and is_zero(basis_as[2] - basis_as[3])
    one_md, one_as = basis_md[2].subs(r, 1), basis_as[2].subs(r, 1)
    single_ok = one_md == bb.count("basis_multdiv") and one_as == bb.count("basis_addsub")
    tabulation = {"general basis tabulation (from BB83 2D and 3D figures)": (
        f"${sympy.latex(basis_md[2])}$ mult/div, ${sympy.latex(basis_as[2])}$ add/sub"
        f"{'' if consistent else ' (2D and 3D figures disagree)'}"),
        "at r = 1 equals BB83's single basis evaluation 28 / 21": "yes" if single_ok else "no"}
    # a cost must be positive at every r = p + 1 the ratios use, and the two figures one cost
    nonpositive = [pv for pv in range(0, 6) if not (basis_md[2].subs(r, pv + 1) > 0 and basis_as[2].subs(r, pv + 1) > 0)]
    if not (consistent and single_ok) or nonpositive:
        return undecided("BB83's figures are not consistent with one another (2D vs 3D segment costs, the single "
                         "basis evaluation 28/21 vs the tabulation at r = 1, or a basis cost that is not positive), "
                         "so the general cost is not determined",
                         evidence={**tabulation, **({"r = p + 1 with a non-positive basis cost": ", ".join(str(pv + 1) for pv in nonpositive)}
                                                    if nonpositive else {})})
    our_md = sympy.expand(ours.count("mults") + ours.count("divs"))
    our_as = ours.count("adds")
    rows, inside = {}, True
    for pv in range(0, 6):
        q_md = sympy.nsimplify(our_md.subs(p, pv) / basis_md[2].subs(r, pv + 1))
        q_as = sympy.nsimplify(our_as.subs(p, pv) / basis_as[2].subs(r, pv + 1))
        rows[f"p = {pv}"] = (f"mult/div {our_md.subs(p, pv)}/{basis_md[2].subs(r, pv + 1)} = {float(q_md):.3f}, "
                             f"add/sub {our_as.subs(p, pv)}/{basis_as[2].subs(r, pv + 1)} = {float(q_as):.3f}")
        if pv in SMALL_P:
            inside &= all(_in_band(100 * q, bands[pv]) for q in (q_md, q_as))
    limit_md = sympy.limit(our_md / basis_md[2].subs(r, p + 1), p, sympy.oo)
    limit_as = sympy.limit(our_as / basis_as[2].subs(r, p + 1), p, sympy.oo)
    rows["p -> oo"] = f"mult/div {limit_md}, add/sub {limit_as}"
    rows.update(tabulation)
    shown = {pv: f"[{low}, {high}{']' if closed else ')'}" for pv, (low, high, closed) in bands.items()}
    method = (f"ratios of BD85's printed counts to BB83 §5.6's general Beta-spline basis costs at r = p + 1 points; "
              f"'roughly {printed} percent' read at its printed precision: at p = 0 both ratios round to {printed}% "
              f"(in {shown[0]}%), at p = 1 both within one unit of it (in {shown[1]}%)")
    if inside:
        return holds(method, f"cost: the ratios lie in {shown[0]}% at p = 0 and {shown[1]}% at p = 1 (p = 0: {rows['p = 0']})",
                     evidence=rows)
    return refuted(method, "cost: some small-p ratio lies outside the band",
                   witness={k: v for k, v in rows.items() if k.startswith("p = ")}, evidence=rows)
