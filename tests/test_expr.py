"""The restricted formula parser accepts arithmetic on declared names and nothing else."""

import pytest
import sympy

from betaverify.claims.expr import ExprError, parse_assignment, parse_expr, parse_name

x, y = sympy.symbols("x y")
SCOPE = {"x": x, "y": y, "c[-2,0]": sympy.Symbol("c[-2,0]")}


@pytest.mark.parametrize(
    "text, expected",
    [
        ("1 + 2*x", 1 + 2 * x),
        ("x^2", x**2),
        ("x**2", x**2),
        ("-x^2", -(x**2)),
        ("2^3^2", sympy.Integer(2) ** 9),
        ("x/2/y", x / 2 / y),
        ("0.375", sympy.Rational(3, 8)),
        (".5e1", sympy.Integer(5)),
        ("1e-3", sympy.Rational(1, 1000)),
        ("-0.4224425847634948", sympy.Rational("-0.4224425847634948")),
        ("c[-2, 0]*x", sympy.Symbol("c[-2,0]") * x),
        ("sqrt(x)", sympy.sqrt(x)),
        ("((x))", x),
    ],
)
def test_accepts_arithmetic_exactly(text, expected):
    assert sympy.simplify(parse_expr(text, SCOPE) - expected) == 0


@pytest.mark.parametrize(
    "text, message",
    [
        ("__import__('os').system('true')", "unexpected character"),
        ("x.real", "unexpected character"),
        ("lambda: 1", "unexpected character ':'"),
        ("lambda", "unknown symbol 'lambda'"),
        ("z + 1", "unknown symbol 'z'"),
        ("x y", "unexpected text"),
        ("2 3", "unexpected text"),
        ("", "empty formula"),
        ("(x + 1", "expected ')'"),
        ("x +", "expected a number"),
        ("x / 0", "division by zero"),
        ("exp(x)", "unknown function 'exp'"),
        ("x = 1", "unexpected character '='"),
        ("c[1.5]", "integer index"),
        ("'x'", "unexpected character"),
    ],
)
def test_rejects_everything_else(text, message):
    with pytest.raises(ExprError, match=message.replace("(", r"\(").replace(")", r"\)")):
        parse_expr(text, SCOPE)


def test_error_names_the_column():
    with pytest.raises(ExprError, match="column 5"):
        parse_expr("x + q", SCOPE)


def test_assignment_and_names():
    target, value = parse_assignment("c[-2, 0] := 2*x", SCOPE)
    assert target == "c[-2,0]" and value == 2 * x
    assert parse_name(" V[1,2] ") == "V[1,2]"
    with pytest.raises(ExprError, match="assignment"):
        parse_assignment("x = 1", SCOPE)
