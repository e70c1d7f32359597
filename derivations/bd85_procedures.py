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

from betaverify.claims import ExprError, claim, erratum, holds, refuted, undecided
from betaverify.claims import approximate
from betaverify.checks import compare_forms
from betaverify.symbolic import SEGMENTS, beta2_basis, find_witness, format_point, is_zero
from betaverify.symbolic.opcount import cost_procedure, reaches_sum

u, beta2, p, r, d = sympy.symbols("u beta2 p r d")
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
    basis = beta2_basis()
    names = [f"b[{s}]" for s in SEGMENTS]
    method = ("procedure executed exactly with the derived coefficients as inputs (b_0 relies on the unity of the "
              "sum); outputs compared with the derived basis")
    try:
        out = proc.run({"u": u, **{n: coefficients[n] for n in proc.inputs if n.startswith("c[")}})
    except ExprError as error:  # a statement reads a name that is neither an input nor assigned before
        return erratum(method, f"compute_b as printed cannot run: {error}",
                       correction={n: sympy.latex(basis[s]) for n, s in zip(names, SEGMENTS)},
                       witness={"undefined name": str(error), "inputs": ", ".join(proc.inputs)})
    return compare_forms({n: out[n] for n in names}, {f"b[{s}]": basis[s] for s in SEGMENTS},
                         domains={"beta2": "nonnegative", "u": "real"}, method=method, what="compute_b",
                         avoid=[beta2 + 12])


def algorithm_count(ctx):
    c = cost_procedure(ctx.entry("compute_c").procedure("compute_c").body)
    b = cost_procedure(ctx.entry("compute_b").procedure("compute_b").body)
    return c, b


@claim("BD85:evaluation-count", section="Evaluation of the basis functions", label="evaluation-count",
       uses=["evaluation-count", "compute_c", "compute_b"],
       title="compute_c once and compute_b at p + 1 points cost 4 + 6(p+1) add/sub, 5 + 8(p+1) mult, 1 div")
def evaluation_count(ctx):
    entry = ctx.entry("evaluation-count")
    c, one = algorithm_count(ctx)
    b = one * (p + 1)
    printed = {n: entry.count(n) for n in ("adds", "mults", "divs")}
    derived = (c.literal + b.literal).as_dict()
    reached = {n: reaches_sum(n, printed[n], [c, b]) for n in printed}
    wrong = [n for n in printed if not reached[n]]
    method = ("statements counted by betaverify.symbolic.opcount (one per + - * /, x^3 = 2 mults, constants folded, "
              "copies free); compute_c once plus compute_b p + 1 times; a printed count holds when it is the literal "
              "count, the shared count (each distinct subexpression once) or between them")
    evidence = {"compute_c": c.markdown(), "compute_b (one u)": one.markdown(),
                **{f"{n} reached": reached[n] for n in printed if reached[n]}}
    if not wrong:
        return holds(method, "evaluation count: adds, mults and divs are reached by the counted procedures",
                     printed=printed, derived=derived, evidence=evidence)
    witness = {}
    for n in wrong:
        point = find_witness(printed[n], derived[n], {"p": "natural"})
        witness[n] = format_point(point) if point else r"\text{differs}"
    evidence.update({f"{n} shared": (c.shared + b.shared).as_dict()[n] for n in wrong})
    return erratum(method, f"evaluation count: printed {', '.join(wrong)} differ from the count", printed=printed,
                   derived=derived, correction={n: derived[n] for n in wrong}, witness=witness, evidence=evidence)


@claim("BD85:cost-50-percent", section="Evaluation of the basis functions", label="cost-50-percent",
       uses=["cost-50-percent", "evaluation-count", "BB83-5-6"],
       title="for small p the Beta2 evaluation costs roughly 50 percent of the general Beta-spline evaluation")
def cost_50(ctx):
    ours = ctx.entry("evaluation-count")
    bb = ctx.entry("BB83-5-6")
    stated = approximate.read(ctx.entry("cost-50-percent"), "percent")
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
    rows, matching = {}, []
    for pv in range(0, 6):
        q_md = sympy.nsimplify(our_md.subs(p, pv) / basis_md[2].subs(r, pv + 1))
        q_as = sympy.nsimplify(our_as.subs(p, pv) / basis_as[2].subs(r, pv + 1))
        rows[f"p = {pv}"] = (f"mult/div {our_md.subs(p, pv)}/{basis_md[2].subs(r, pv + 1)} = {float(q_md):.3f} "
                             f"({stated.why(100 * q_md)}), add/sub {our_as.subs(p, pv)}/{basis_as[2].subs(r, pv + 1)} = "
                             f"{float(q_as):.3f} ({stated.why(100 * q_as)})")
        if all(stated.matches(100 * q) for q in (q_md, q_as)):
            matching.append(pv)
    limit_md = sympy.limit(our_md / basis_md[2].subs(r, p + 1), p, sympy.oo)
    limit_as = sympy.limit(our_as / basis_as[2].subs(r, p + 1), p, sympy.oo)
    rows["p -> oo"] = f"mult/div {limit_md}, add/sub {limit_as}"
    rows.update(tabulation)
    low, high = stated.band()
    method = (f"ratios of BD85's printed counts to BB83 §5.6's general Beta-spline basis costs at r = p + 1 points, "
              f"judged by the rule of betaverify.claims.approximate ('{stated.qualifier} {stated.printed.text} percent': "
              f"[{low}, {high}]%); 'small p' is not quantified, so the statement is held to the smallest p, p = 0, "
              f"and the p at which it stops holding is reported")
    rows["p at which both ratios are roughly the printed percentage"] = ", ".join(map(str, matching)) or "none"
    if 0 in matching:
        last = max(pv for pv in range(0, 6) if all(q in matching for q in range(pv + 1)))
        return holds(method, f"cost: at p = 0 both ratios are in [{low}, {high}]% ({rows['p = 0']}); the rule holds "
                     f"for p <= {last}" + ("" if last == 5 else f" and fails at p = {last + 1}"), evidence=rows)
    return refuted(method, f"cost: at p = 0 a ratio lies outside [{low}, {high}]%",
                   witness={"p = 0": rows["p = 0"]}, evidence=rows)
