"""BD85, derivation of the Beta2-spline basis: the joint conditions E8-E10 and the
15 scalar constraints they give, the unity condition (three of its four parts are
implied by the constraints), and the beta2 = 0 case.

The printed constraints are transcribed in the indexed-symbol convention of
``papers/bd85.derivation.toml``: ``c[r,g]`` is the coefficient of ``u^g`` in
``b_r``, ``b[r]`` is ``b_r(u) = sum_g c[r,g] u^g`` and ``b[r,k,x]`` is
``d^k b_r / du^k`` at ``u = x``. The independent side is
``basis_system([JointRule(1, beta2)] * 5)``, whose unknowns are the same
coefficients; both are compared as linear forms in those unknowns.
"""

import sympy
from sympy.polys.matrices import DomainMatrix

from betaverify.claims import claim, erratum, holds, refuted
from betaverify.symbolic import (
    SEGMENT_NAMES,
    SEGMENTS,
    JointRule,
    basis_system,
    beta2_basis,
    find_witness,
    format_point,
    is_zero,
)

u, beta2 = sympy.symbols("u beta2")
SYSTEM = basis_system([JointRule(sympy.Integer(1), beta2)] * 5)
QQ_B2 = sympy.QQ.frac_field(beta2)

#: Printed constraint name -> (joint of basis_system, derivative order). The paper
#: lists each group from the b_-2 end (joint 4 of basis_system) to the b_1 end (joint 0).
GROUPS = {"p": 0, "d": 1, "k": 2}


def coefficient(r: int, g: int) -> sympy.Symbol:
    return SYSTEM.unknowns[(r, g)]


def convention() -> dict[sympy.Symbol, sympy.Expr]:
    """The substitution turning the indexed printed symbols into the system's unknowns."""
    subs: dict[sympy.Symbol, sympy.Expr] = {}
    for r in SEGMENTS:
        segment = sum(coefficient(r, g) * u**g for g in range(4))
        subs[sympy.Symbol(f"b[{r}]")] = segment
        for g in range(4):
            subs[sympy.Symbol(f"c[{r},{g}]")] = coefficient(r, g)
        for k in range(3):
            for x in (0, 1):
                subs[sympy.Symbol(f"b[{r},{k},{x}]")] = sympy.diff(segment, u, k).subs(u, x)
    return subs


def same_equation(printed: sympy.Expr, derived: sympy.Expr) -> bool:
    """Equal as equations: ``lhs - rhs`` agree up to the side they are written on."""
    return is_zero(printed - derived) or is_zero(printed + derived)


@claim("BD85:E8-E10", section="Derivation of the Beta2-spline basis functions", label="E8-E10",
       uses=["E8-E10"],
       title="the joint conditions E8-E10 and the 15 printed constraints are those of G2 with beta1 = 1")
def e8_e10(ctx):
    entry = ctx.entry("E8-E10")
    rule = JointRule(sympy.Integer(1), beta2)
    q = [sympy.Symbol(f"Q[{k}]") for k in range(3)]
    qn = [sympy.Symbol(f"Qn[{k}]") for k in range(3)]
    derived = {f"E{8 + k}": qn[k] - rule.right_from_left(q)[k] for k in range(3)}
    subs = convention()
    generated = [sympy.expand(e) for e in SYSTEM.equations[:15]]
    for group, order in GROUPS.items():
        for j in range(5):
            derived[f"{group}{j}"] = generated[3 * (4 - j) + order]
    printed = {n: sympy.expand(entry.equation(n).subs(subs)) for n in derived}
    equivalent = []
    wrong = []
    for n in derived:
        if same_equation(printed[n], derived[n]):
            continue
        group, j = n[0], n[1:]
        if group in GROUPS and j.isdigit():
            # the printed form may drop terms that the lower-order conditions at the same joint make zero
            joint, order = 4 - int(j), GROUPS[group]
            lower = [generated[3 * joint + o] for o in range(order + 1)]
            if _rank(lower + [printed[n]]) == _rank(lower):
                equivalent.append(n)
                continue
        wrong.append(n)
    method = ("per coordinate, E8-E10 against JointRule(1, beta2) (R(0) = L(1), R'(0) = L'(1), "
              "R''(0) = L''(1) + beta2 L'(1)); the 15 constraints against basis_system([JointRule(1, beta2)]*5), "
              "each printed b[r,k,x] expanded in the unknown coefficients, compared as linear forms up to sides")
    if not wrong:
        note = (f"; {', '.join(equivalent)} equal the generated equation only modulo the lower-order conditions "
                "at the same joint (a term they make zero is not printed)") if equivalent else ""
        return holds(method, f"E8-E10: all {len(derived)} printed conditions agree with the generated system{note}",
                     printed={n: entry.equation(n) for n in derived}, derived=derived,
                     evidence={f"{n} (generated)": sympy.Eq(derived[n], 0) for n in equivalent})
    witness = {}
    for n in wrong:
        point = find_witness(printed[n], derived[n], {})
        witness[n] = format_point(point) if point else r"\text{nonzero difference}"
    return erratum(method, f"E8-E10: printed {', '.join(wrong)} differ from the generated system",
                   printed={n: entry.equation(n) for n in wrong}, derived=derived,
                   correction={n: sympy.Eq(derived[n], 0) for n in wrong}, witness=witness)


def _rank(rows: list[sympy.Expr]) -> int:
    """Rank over Q(beta2) of ``rows`` as affine equations in the unknown coefficients: the
    augmented matrix, so an equation lies in the span of others only with its constant
    (``1 = b`` is not implied by ``0 = b``)."""
    unknowns = list(SYSTEM.unknowns.values())
    a, b = sympy.linear_eq_to_matrix(rows, unknowns)
    return DomainMatrix.from_Matrix(a.row_join(b)).convert_to(QQ_B2).rank()


@claim("BD85:unity-redundant", section="Derivation of the Beta2-spline basis functions", label="unity",
       uses=["unity"],
       title="three of the four unity conditions follow from the 15 constraints; the constant one completes the system")
def unity_redundant(ctx):
    entry = ctx.entry("unity")
    subs = convention()
    unity = sympy.Poly(sympy.expand(entry.equation("unity").subs(subs)), u)
    parts = {g: unity.coeff_monomial(u**g) for g in range(4)}
    constraints = [sympy.expand(e) for e in SYSTEM.equations[:15]]
    base = _rank(constraints)
    homogeneous = {g: parts[g] - parts[g].subs({c: 0 for c in SYSTEM.unknowns.values()}) for g in parts}
    implied = {g: _rank(constraints + [homogeneous[g]]) == base for g in parts}
    # an implied homogeneous row is consistent only if its constant is 0 on the solution set
    solution = {coefficient(r, g): sympy.Poly(beta2_basis()[r], u).coeff_monomial(u**g) for r in SEGMENTS for g in range(4)}
    satisfied = {g: is_zero(parts[g].subs(solution)) for g in parts}
    dependent = [g for g in parts if implied[g]]
    independent = [g for g in parts if not implied[g]]
    remaining = sympy.expand(entry.equation("remaining").subs(subs))
    full = constraints + [remaining]
    full_rank = _rank(full)
    a, _ = sympy.linear_eq_to_matrix(full, list(SYSTEM.unknowns.values()))
    dm = DomainMatrix.from_Matrix(a).convert_to(sympy.QQ[beta2])
    det = sympy.factor(dm.domain.to_sympy(dm.det()))
    evidence = {
        "rank of the 15 constraints over Q(beta2)": base,
        "unity parts implied (power of u)": ", ".join(f"u^{g}: {'yes' if implied[g] else 'no'}" for g in parts),
        "rank with the printed remaining constraint": full_rank,
        "determinant of the completed 16x16 system": det,
        "real roots of the determinant": ", ".join(f"${sympy.latex(x)}$" for x in sympy.real_roots(sympy.Poly(det, beta2))),
    }
    printed_n = int(entry.parameter("dependent"))
    remaining_is_the_independent_part = len(independent) == 1 and same_equation(remaining, parts[independent[0]])
    ok = (len(dependent) == printed_n and remaining_is_the_independent_part and full_rank == 16
          and all(satisfied.values()))
    method = ("ranks over Q(beta2) by DomainMatrix: each unity part (coefficient of u^g of the printed sum) "
              "appended to the 15 generated constraints; the printed remaining constraint appended to complete the system")
    if ok:
        return holds(method, f"unity: u^{', u^'.join(map(str, dependent))} parts lie in the row space of the 15 constraints "
                     f"(rank stays {base}); the constant part is independent and completes the rank to 16",
                     printed={"unity": entry.equation("unity"), "remaining": entry.equation("remaining")},
                     evidence=evidence)
    return refuted(method, f"unity: {len(dependent)} parts are implied (printed {printed_n}); "
                   f"remaining constraint {'is' if remaining_is_the_independent_part else 'is not'} the independent part; rank {full_rank}",
                   witness={"implied parts": ", ".join(f"u^{g}" for g in dependent) or "none",
                            "independent parts": ", ".join(f"u^{g}" for g in independent) or "none"},
                   printed={"unity": entry.equation("unity"), "remaining": entry.equation("remaining")},
                   evidence=evidence)


def cox_de_boor(degree: int, first: int = 0) -> dict[int, sympy.Expr]:
    """``{k: N(t) on [k, k + 1)}``: the pieces of the B-spline of ``degree`` on the integer knots ``first, ...,
    first + degree + 1``, by the Cox-de Boor recursion (``N_{j,0}`` the indicator of ``[j, j + 1)``,
    ``N_{j,p} = (t - j)/p N_{j,p-1} + (j + p + 1 - t)/p N_{j+1,p-1}`` for unit knot spacing). Independent of the
    G2/C2 constraint solver."""
    tt = sympy.Symbol("t")

    def pieces(j: int, p: int) -> dict[int, sympy.Expr]:
        if p == 0:
            return {j: sympy.Integer(1)}
        out: dict[int, sympy.Expr] = {}
        for k, f in pieces(j, p - 1).items():
            out[k] = out.get(k, 0) + (tt - j) / p * f
        for k, f in pieces(j + 1, p - 1).items():
            out[k] = out.get(k, 0) + (j + p + 1 - tt) / p * f
        return {k: sympy.expand(f) for k, f in out.items()}

    return pieces(first, degree)


def reference_bspline_basis() -> dict[int, sympy.Expr]:
    """The uniform cubic B-spline segments ``b_r(u)`` from :func:`cox_de_boor`: ``b_r`` is the piece of the B-spline
    on knots 0..4 over ``[1 - r, 2 - r]`` (``b_1`` leftmost, ``b_{-2}`` rightmost), in the local ``u``."""
    tt = sympy.Symbol("t")
    pieces = cox_de_boor(3)
    return {r: sympy.expand(pieces[1 - r].subs(tt, u + 1 - r)) for r in SEGMENTS}


@claim("BD85:beta2-zero", section="Behavior of beta2", label="beta2-zero", uses=["beta2-zero", "E8-E10", "E12"],
       title="at beta2 = 0, E10 is second-derivative continuity and the Beta2-spline is the uniform cubic B-spline")
def beta2_zero(ctx):
    value = ctx.entry("beta2-zero").parameter("beta2")
    e10 = ctx.entry("E8-E10").equation("E10").subs(beta2, value)
    c2 = sympy.Symbol("Qn[2]") - sympy.Symbol("Q[2]")
    printed_basis = {n: ctx.entry("E12").expr(n).subs(beta2, value) for n in SEGMENT_NAMES.values()}
    derived_basis = {SEGMENT_NAMES[r]: sympy.expand(b.subs(beta2, value)) for r, b in beta2_basis().items()}
    bspline = {SEGMENT_NAMES[r]: b for r, b in reference_bspline_basis().items()}
    wrong = [n for n in bspline if not is_zero(derived_basis[n] - bspline[n])]
    wrong += [f"E12 {n}" for n in bspline if not is_zero(printed_basis[n] - bspline[n])]
    if not same_equation(e10, c2):
        wrong.append("E10")
    method = ("the Beta2 basis (G2 system, beta1 = 1) and printed E12 at the given beta2 compared with the uniform "
              "cubic B-spline basis built independently of the constraint solver, by the Cox-de Boor recursion on the "
              "knots 0..4 (segment b_r is the piece on [1 - r, 2 - r]); E10 at beta2 compared with Qn[2] = Q[2]")
    if not wrong:
        return holds(method, f"beta2 = {value}: E10 is C2 and the basis (derived and printed) is the uniform cubic B-spline",
                     derived=bspline)
    witness = {}
    for n in wrong:
        if n == "E10":
            witness[n] = sympy.latex(sympy.Eq(e10, 0))
            continue
        name = n.split()[-1]
        have = printed_basis[name] if n.startswith("E12") else derived_basis[name]
        point = find_witness(have, bspline[name], {"u": "real"})
        witness[n] = format_point(point) if point else r"\text{differs}"
    return refuted(method, f"beta2 = {value}: {', '.join(wrong)} differ from the uniform cubic B-spline",
                   witness=witness, derived=bspline)


@claim("BD85:symmetry", section="Derivation of the Beta2-spline basis functions", label="symmetry",
       uses=["symmetry", "E12"],
       title="b_-2(u) = b_1(1-u) and b_-1(u) = b_0(1-u) for the Beta2-spline basis")
def symmetry(ctx):
    entry = ctx.entry("symmetry")
    derived = beta2_basis()
    printed_basis = {r: ctx.entry("E12").expr(SEGMENT_NAMES[r]) for r in SEGMENTS}
    failures = {}
    residuals = {}
    for name in entry.equations:
        for label, basis in (("derived", derived), ("E12", printed_basis)):
            subs = {sympy.Symbol(f"b[{r}]"): basis[r] for r in SEGMENTS}
            subs.update({sympy.Symbol(f"brev[{r}]"): basis[r].subs(u, 1 - u) for r in SEGMENTS})
            residual = sympy.cancel(entry.equation(name).xreplace(subs))
            residuals[f"{name} ({label})"] = residual
            if not is_zero(residual):
                point = find_witness(residual, sympy.Integer(0), ctx.domains(), avoid=[beta2 + 12])
                failures[f"{name} ({label})"] = (format_point(point) + rf":\ \text{{residual}} = {sympy.latex(residual.subs(point))}"
                                                 if point else r"\text{nonzero residual}")
    method = "each printed symmetry substituted with b_r(u) and b_r(1-u) of the derived basis and of printed E12; residual cancelled exactly"
    if not failures:
        return holds(method, f"symmetry: {len(entry.equations)} identities hold exactly for the derived and the printed basis",
                     printed=dict(entry.equations), evidence=residuals)
    return refuted(method, f"symmetry: {', '.join(failures)} fail", witness=failures, printed=dict(entry.equations))
