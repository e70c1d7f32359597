"""Beta-spline surfaces against exact SymPy twins (E19/E20, E28), and their G2 seams."""

import numpy as np
import pytest
import sympy

import betaverify.numeric as bn
from betaverify.symbolic import SEGMENTS, beta_spline_basis
from betaverify.symbolic.continuous import quintic_hermite

u, v, b1s, b2s = sympy.symbols("u v beta1 beta2")
R = sympy.Rational

MESH = [[[R(i), R(j), R((i * j) % 3) - R(i, 2)] for j in range(5)] for i in range(5)]
ALPHA1 = [[R(1), R(2), R(1, 2)], [R(3, 2), R(1), R(2)], [R(1, 2), R(5, 2), R(1)]]
ALPHA2 = [[R(0), R(1), R(3)], [R(2), R(0), R(1, 2)], [R(1), R(4), R(0)]]
POINTS = [(0, 1, R(1, 3), R(1, 2)), (1, 0, R(3, 4), R(1, 5)), (1, 1, R(0), R(1)), (0, 0, R(2, 7), R(0))]
ORDERS = [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)]


class Jet:
    """Exact truncated bivariate Taylor polynomial ``sum c[i, j] h^i k^j``, ``i + j <= 2``."""

    def __init__(self, c):
        self.c = {key: val for key, val in c.items() if key[0] + key[1] <= 2}

    @staticmethod
    def const(x):
        return Jet({(0, 0): sympy.nsimplify(x)})

    def __add__(self, other):
        other = other if isinstance(other, Jet) else Jet.const(other)
        keys = set(self.c) | set(other.c)
        return Jet({key: self.c.get(key, 0) + other.c.get(key, 0) for key in keys})

    __radd__ = __add__

    def __mul__(self, other):
        other = other if isinstance(other, Jet) else Jet.const(other)
        out = {}
        for (i, j), a in self.c.items():
            for (k, m), b in other.c.items():
                if i + j + k + m <= 2:
                    out[i + k, j + m] = out.get((i + k, j + m), 0) + a * b
        return Jet(out)

    __rmul__ = __mul__

    def __sub__(self, other):
        return self + (-1) * other

    def __rsub__(self, other):
        return (-1) * self + other

    def inverse(self):
        a0 = self.c[0, 0]
        rest = self - a0  # nilpotent part: 1/(a0 + r) = (1 - r/a0 + (r/a0)^2) / a0
        x = rest * (1 / a0)
        return (Jet.const(1) - x + x * x) * (1 / a0)

    def partial(self, i, j):
        return self.c.get((i, j), 0) * sympy.factorial(i) * sympy.factorial(j)


def poly_at(expr, values):
    """Evaluate a polynomial ``expr`` in the given symbols at Jets (Horner-free, exact)."""
    syms = list(values)
    poly = sympy.Poly(sympy.expand(expr), *syms)
    total = Jet.const(0)
    for powers, coeff in poly.terms():
        term = Jet.const(coeff)
        for sym, e in zip(syms, powers):
            for _ in range(e):
                term = term * values[sym]
        total = total + term
    return total


def exact_partials(kind, p, q, x, y):
    """Exact ``{(i, j): d^{i+j} Q / du^i dv^j}`` at rational ``(x, y)``, ``i + j <= 2``,
    by truncated Taylor arithmetic on the exact building blocks (basis numerators over
    ``delta`` from beta_spline_basis, E26 weights from quintic_hermite, E28 blend)."""
    ju = Jet({(0, 0): x, (1, 0): 1})
    jv = Jet({(0, 0): y, (0, 1): 1})
    if kind == "uniform":
        b1, b2 = Jet.const(R(3, 2)), Jet.const(R(2))
    else:
        s = poly_at(quintic_hermite(sympy.Integer(0), sympy.Integer(1), u), {u: ju})
        t = poly_at(quintic_hermite(sympy.Integer(0), sympy.Integer(1), u), {u: jv})

        def e28(a):  # bilinear blend of the corner alphas with the E26 weights s, t
            return (1 - s) * (1 - t) * a[p][q] + s * (1 - t) * a[p + 1][q] + (1 - s) * t * a[p][q + 1] + s * t * a[p + 1][q + 1]

        b1, b2 = e28(ALPHA1), e28(ALPHA2)
    basis = beta_spline_basis()
    fr = {r: sympy.fraction(sympy.together(basis[r])) for r in SEGMENTS}
    delta = fr[1][1]
    assert all(sympy.expand(fr[r][1] - delta) == 0 for r in SEGMENTS)
    inv = poly_at(delta, {b1s: b1, b2s: b2}).inverse()
    wu = {r: poly_at(fr[r][0], {b1s: b1, b2s: b2, u: ju}) * inv for r in SEGMENTS}
    wv = {r: poly_at(fr[r][0], {b1s: b1, b2s: b2, u: jv}) * inv for r in SEGMENTS}
    out = {o: [] for o in ORDERS}
    for k in range(3):
        qk = sum((wu[ra] * wv[rb] * MESH[p + a][q + b][k] for a, ra in enumerate(SEGMENTS) for b, rb in enumerate(SEGMENTS)), Jet.const(0))
        for o in ORDERS:
            out[o].append(float(qk.partial(*o)))
    return out


def numeric(kind):
    mesh = np.array(MESH, dtype=float)
    if kind == "uniform":
        return bn.UniformBetaSplineSurface(mesh, 1.5, 2.0)
    return bn.ContinuousBetaSplineSurface(mesh, np.array(ALPHA1, dtype=float), np.array(ALPHA2, dtype=float))


@pytest.mark.parametrize("kind", ["uniform", "continuous"])
def test_surface_values_and_partials_match_exact_sympy(kind):
    surf = numeric(kind)
    for p, q, x, y in POINTS:
        exact = exact_partials(kind, p, q, x, y)
        for ou, ov in ORDERS:
            want = exact[ou, ov]
            got = np.asarray(surf.partial_at(p, q, float(x), float(y), ou, ov))
            assert np.abs(got - want).max() <= 1e-12 * max(1.0, np.abs(want).max()), (kind, p, q, ou, ov, got, want)


def test_uniform_surface_with_beta_1_0_is_tensor_bspline():
    from scipy.interpolate import BSpline

    rng = np.random.default_rng(0)
    mesh = rng.normal(size=(6, 7, 3))
    surf = bn.UniformBetaSplineSurface(mesh, 1.0, 0.0)
    tu, tv = rng.uniform(0, 3, 20), rng.uniform(0, 4, 20)
    knots_u, knots_v = np.arange(10.0) - 3, np.arange(11.0) - 3
    # tensor product: B-spline in u of the B-spline-in-v curves of each mesh row
    rows = np.stack([BSpline(knots_v, mesh[i], 3)(tv) for i in range(6)])  # (6, 20, 3)
    ref = np.stack([BSpline(knots_u, rows[:, k], 3)(tu[k]) for k in range(20)])
    np.testing.assert_allclose(np.asarray(surf(tu, tv)), ref, atol=1e-13)


def test_sphere_like_cap_has_positive_gaussian_curvature():
    g = np.linspace(-1.0, 1.0, 6)
    x, y = np.meshgrid(g, g, indexing="ij")
    mesh = np.stack([x, y, -(x * x + y * y)], axis=-1)
    surf = bn.UniformBetaSplineSurface(mesh, 1.0, 0.0)
    assert (np.asarray(surf.gaussian_curvature(np.array([1.5]), np.array([1.5]))) > 0).all()


@pytest.mark.parametrize("direction", ["u", "v"])
def test_surface_seams_are_g2(direction):
    rng = np.random.default_rng(2)
    mesh = rng.normal(size=(7, 6, 3))
    for surf in (
        bn.UniformBetaSplineSurface(mesh, 1.7, 3.0),
        bn.ContinuousBetaSplineSurface(mesh, rng.uniform(0.5, 2, (5, 4)), rng.uniform(0, 3, (5, 4))),
    ):
        res = bn.surface_joint_continuity(surf, direction)
        scale = float(res.scale) + 1
        worst = res.max_abs()
        for name in ("e13", "e14", "e15", "tangent_jump"):
            assert worst[name] <= 1e-11 * scale, (type(surf).__name__, name, worst)
        assert worst["curvature_jump"] <= 1e-8 * scale


def test_surface_seams_break_with_nonzero_interpolant_derivatives():
    rng = np.random.default_rng(3)
    mesh = rng.normal(size=(7, 6, 3))
    surf = bn.ContinuousBetaSplineSurface(
        mesh, rng.uniform(6, 8, (5, 4)), rng.uniform(0, 3, (5, 4)), interpolant=bn.Interpolant.hermite(2, 5, 3)
    )
    assert bn.surface_joint_continuity(surf, "u").max_abs()["e14"] > 1e-3


def test_geometry_is_the_same_traced_and_broadcasts_its_parameters():
    """The public methods (one jit on the surface flattened once) against the same methods
    traced inside the caller's jit, where the surface is a traced pytree; tu, tv broadcast;
    normals and curvatures consistent with the partials and each other."""
    import jax

    rng = np.random.default_rng(4)
    mesh = np.stack(np.meshgrid(np.arange(6.0), np.arange(6.0), indexing="ij"), axis=-1)
    mesh = np.concatenate([mesh, 0.3 * rng.normal(size=(6, 6, 1))], axis=-1)
    surf = bn.ContinuousBetaSplineSurface(mesh, rng.uniform(0.5, 2, (4, 4)), rng.uniform(0, 3, (4, 4)))
    tu, tv = rng.uniform(0, 3, (4, 1)), rng.uniform(0, 3, (1, 5))
    methods = ["evaluate", "normal", "gaussian_curvature", "mean_curvature"]
    with jax.enable_x64(True):
        traced = jax.jit(lambda s, a, b: [getattr(s, m)(a, b) for m in methods] + [s.partial(a, b, 1, 1)])(surf, tu, tv)
    direct = [getattr(surf, m)(tu, tv) for m in methods] + [surf.partial(tu, tv, 1, 1)]
    for name, a, b in zip(methods + ["partial"], direct, traced):
        assert a.shape[:2] == (4, 5), name
        np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-13, atol=1e-13, err_msg=name)
    forms = surf.fundamental_forms(tu, tv)
    e, f, g, l, m, n = (np.asarray(x) for x in forms)
    np.testing.assert_allclose((l * n - m * m) / (e * g - f * f), np.asarray(direct[2]), rtol=1e-13)
    # The same results are consistent: unit normals orthogonal to both partials, real
    # principal curvatures (H^2 >= K); and a flat mesh has zero curvature.
    normal, k, h = (np.asarray(direct[i]) for i in (1, 2, 3))
    qu, qv = np.asarray(surf.partial(tu, tv, 1, 0)), np.asarray(surf.partial(tu, tv, 0, 1))
    np.testing.assert_allclose(np.linalg.norm(normal, axis=-1), 1.0, atol=1e-14)
    assert np.abs(np.sum(normal * qu, -1)).max() < 1e-13 and np.abs(np.sum(normal * qv, -1)).max() < 1e-13
    assert (h * h - k >= -1e-12).all() and np.ptp(k) > 1e-3  # curved: the checks are not of zeros
    flat = bn.UniformBetaSplineSurface(np.concatenate([mesh[..., :2], np.zeros((6, 6, 1))], -1), 1.3, 2.0)
    assert np.abs(np.asarray(flat.gaussian_curvature(tu, tv))).max() < 1e-13
    assert np.abs(np.asarray(flat.mean_curvature(tu, tv))).max() < 1e-13
    with pytest.raises(ValueError, match="need d = 3"):
        bn.UniformBetaSplineSurface(mesh[..., :2], 1.0, 0.0).normal(tu, tv)
    with pytest.raises(ValueError, match="tu"):
        surf(np.array([-1.0]), np.array([1.0]))


def test_uniform_surface_power_table_is_the_basis_weight_kernel():
    """The uniform surface evaluates patches from power coefficients gathered per point; on a
    mesh with more patches in u than in v they are the basis weights contracted with the 4 x 4
    mesh, for every partial of the curvatures, direct and traced; the table with u and v
    swapped is not."""
    import jax
    import jax.numpy as jnp

    from betaverify.numeric import surfaces

    rng = np.random.default_rng(5)
    surf = bn.UniformBetaSplineSurface(rng.normal(size=(9, 6, 3)), 1.3, 4.0)
    tu, tv = rng.uniform(0, 6, 300), rng.uniform(0, 3, 300)
    orders = surfaces.SECOND_ORDER
    with jax.enable_x64(True):
        p, q, x, y = surf.locate(jnp.asarray(tu), jnp.asarray(tv))
        weights = surfaces._patch_partials(surf, None, p, q, x, y, orders)
        table = surf._patch_table()
        swapped = jnp.swapaxes(surf.power_coefficients(), 2, 3).reshape(table.shape)
        traced = jax.jit(lambda s, a, b: [s.partial(a, b, ou, ov) for ou, ov in orders])(surf, tu, tv)
        wrong = surfaces._patch_partials(surf, swapped, p, q, x, y, orders)
    direct = [surf.partial(tu, tv, ou, ov) for ou, ov in orders]
    for (ou, ov), w, a, b, bad in zip(orders, weights, direct, traced, wrong):
        scale = float(np.abs(np.asarray(w)).max())
        np.testing.assert_allclose(np.asarray(a), np.asarray(w), atol=1e-13 * scale, err_msg=str((ou, ov)))
        np.testing.assert_allclose(np.asarray(b), np.asarray(a), atol=1e-13 * scale, err_msg=str((ou, ov)))
        assert np.abs(np.asarray(bad) - np.asarray(w)).max() > 1e-3 * scale, (ou, ov)
