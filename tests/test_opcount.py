"""Operation counting of procedures as written (betaverify.symbolic.opcount)."""

import pytest
import sympy

from betaverify.symbolic.bezier import de_casteljau, power_matrix, split_matrices, to_bernstein
from betaverify.symbolic.opcount import D, OpCount, OpCountError, count_expression, count_procedure, count_statements


def test_scalar_arithmetic_counts_each_binary_operation():
    c, vec = count_expression("a + b*c - d/e")
    assert (c.adds, c.mults, c.divs, vec) == (2, 1, 1, False)


def test_literals_fold_and_negated_literals_are_free():
    c, _ = count_expression("-3*gamma*(beta2 + 4)")
    assert (c.adds, c.mults) == (1, 2)
    c, _ = count_expression("2*3 + 0.25")
    assert (c.adds, c.mults) == (0, 0)


def test_negation_of_a_variable_is_a_subtraction_unless_free():
    assert count_expression("-x")[0].adds == 1
    assert count_expression("-x", negation="free")[0].adds == 0


def test_powers_square_and_multiply_or_repeated():
    assert count_expression("x^3")[0].mults == 2
    assert count_expression("x^8")[0].mults == 3
    assert count_expression("x^8", power="repeated")[0].mults == 7
    assert count_expression("x**2")[0].mults == 1


def test_vector_operations_cost_d_each_and_locals_inherit_kind():
    body = ["T := tau3*(V2 - V0)", "W1 := V1 + T", "W2 := V2 - T"]
    items = count_statements(body, vectors=r"V\d")
    assert [i.vector for i in items] == [True, True, True]
    total = count_procedure(body, vectors=r"V\d")
    assert (total.adds, total.mults, total.divs) == (3 * D, D, 0)


def test_vector_predicates_set_regex_callable_agree():
    body = ["W := a*(V[0,0] + V[1,1])"]
    by_set = count_procedure(body, vectors={"V[0,0]", "V[1,1]"})
    by_regex = count_procedure(body, vectors=r"V\[.*\]")
    by_callable = count_procedure(body, vectors=lambda n: n.startswith("V["))
    assert by_set == by_regex == by_callable == OpCount(D, D, sympy.Integer(0))


def test_copies_are_free():
    assert count_procedure(["x := y", "z := x"]) == OpCount()


def test_counts_add_and_repeat_symbolically():
    k = sympy.Symbol("k")
    c = OpCount(sympy.Integer(9) * D, 8 * D, sympy.Integer(0)) * k + OpCount(2 + 7 * D, 1 + 5 * D, sympy.Integer(1))
    assert sympy.expand(c.adds - (2 + 7 * D + 9 * D * k)) == 0
    assert c.mult_div == sympy.expand(2 + 5 * D + 8 * D * k)


def test_functions_counted_separately():
    c, _ = count_expression("sqrt(x*x + y*y)")
    assert dict(c.other) == {"sqrt": 1} and c.adds == 1 and c.mults == 2


@pytest.mark.parametrize(
    "text",
    ["V0 + 1", "V0*V1", "x/V0", "V0^2", "x^y", "a +", "a $ b", "x := 1"],
)
def test_operations_outside_the_model_are_rejected(text):
    with pytest.raises(OpCountError):
        count_expression(text, vectors={"V0", "V1"})


def test_statement_without_assignment_is_rejected():
    with pytest.raises(OpCountError):
        count_statements(["x + 1"])


def test_bezier_primitives_match_definitions():
    u, t = sympy.symbols("u t")
    assert power_matrix(3) == sympy.Matrix([[1, 0, 0, 0], [-3, 3, 0, 0], [3, -6, 3, 0], [-1, 3, -3, 1]])
    assert to_bernstein(u, u, 3) == [0, sympy.Rational(1, 3), sympy.Rational(2, 3), 1]
    left, right = split_matrices(3)
    assert left[3, :] == right[0, :]
    p = sympy.symbols("p0:4")
    lft, rgt = de_casteljau(p, t)
    assert lft[0] == p[0] and rgt[-1] == p[3] and sympy.expand(lft[-1] - rgt[0]) == 0


def test_a_recomputed_named_product_is_shared_until_its_name_or_a_factor_changes():
    from betaverify.symbolic.opcount import cost_procedure

    body = ["T21 := tau5*V[2,1]", "x := a + tau5*V[2,1]", "y := tau5*V[2,11] + tau55*V[2,1]"]
    cost = cost_procedure(body)
    assert cost.literal == count_procedure(body)
    assert cost.shared.mults == cost.literal.mults - 1
    assert [(r.expression, r.uses, r.name) for r in cost.reuses] == [("(tau5 * V[2,1])", 2, "T21")]
    # once a factor or the name is assigned again, the product is a new value
    assert cost_procedure(["t := a*b", "a := 1", "z := a*b"]).reuses == ()
    assert cost_procedure(["t := a*b", "t := c", "z := a*b"]).shared.mults == 1