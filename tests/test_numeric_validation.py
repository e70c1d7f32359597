"""Bad input gets a ValueError naming the value and the rule; float64 without global side effects."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import betaverify.numeric as bn

V = np.random.default_rng(0).normal(size=(6, 2))
A1, A2 = np.ones(4), np.zeros(4)


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: bn.UniformBetaSpline(np.where(np.arange(12).reshape(6, 2) == 3, np.nan, V)), "finite"),
        (lambda: bn.UniformBetaSpline(np.where(np.arange(12).reshape(6, 2) == 3, np.inf, V)), "finite"),
        (lambda: bn.UniformBetaSpline(V, 1.0, -(2 + 4 + 4 + 2)), "delta"),
        (lambda: bn.UniformBetaSpline(V, 2.0, -(2 * 8 + 4 * 4 + 4 * 2 + 2)), "delta"),
        (lambda: bn.UniformBetaSpline(V, 0.0, 1.0), "beta1 must be > 0"),
        (lambda: bn.UniformBetaSpline(V, -1.0, 1.0), "beta1 must be > 0"),
        (lambda: bn.UniformBetaSpline(V, np.nan, 1.0), "finite"),
        (lambda: bn.UniformBetaSpline(V[:3]), "at least 4"),
        (lambda: bn.UniformBetaSpline(V[:, :0]), "d >= 1"),
        (lambda: bn.UniformBetaSpline(V.ravel()), r"shape \(n, d\)"),
        (lambda: bn.UniformBetaSpline(V, np.ones(2)), "dimension"),
        (lambda: bn.ContinuousBetaSpline(V, np.ones(3), A2), "length n - 2 = 4"),
        (lambda: bn.ContinuousBetaSpline(V, A1, np.zeros(5)), "length n - 2 = 4"),
        (lambda: bn.ContinuousBetaSpline(V, 1.0, A2), "one value per joint"),
        (lambda: bn.ContinuousBetaSpline(V, np.array([1.0, 0.0, 1.0, 1.0]), A2), "alpha1 must be > 0"),
        (lambda: bn.ContinuousBetaSpline(V, A1, np.array([0.0, -12.0, 0.0, 0.0])), "delta"),
        (lambda: bn.ContinuousBetaSpline(V, A1, np.array([0.0, np.inf, 0.0, 0.0])), "finite"),
        # delta is +8 at one joint and -1 at the next: it must cross zero on the segment
        (lambda: bn.ContinuousBetaSpline(V, A1, np.array([-4.0, -13.0, 0.0, 0.0])), "vanishes or changes sign"),
        (lambda: bn.ContinuousBetaSpline(V, A1, A2, interpolant="E26"), "Interpolant"),
        (lambda: bn.ContinuousBetaSpline(V, A1, A2, interpolant=bn.Interpolant.hermite(1, -20.0)), "beta1"),
        (lambda: bn.NaiveBetaSpline(V, A1, np.ones(3)), "length"),
        (lambda: bn.NaiveBetaSpline(V, -A1, A2), "alpha1 must be > 0"),
        (lambda: bn.UniformBetaSplineSurface(np.zeros((3, 5, 3))), "4 x 4"),
        (lambda: bn.UniformBetaSplineSurface(np.zeros((5, 5))), r"\(m, n, d\)"),
        (lambda: bn.UniformBetaSplineSurface(np.zeros((5, 5, 3)), 1.0, -12.0), "delta"),
        (lambda: bn.ContinuousBetaSplineSurface(np.zeros((5, 5, 3)), np.ones((3, 2)), np.zeros((3, 3))), r"\(m - 2, n - 2\)"),
        (lambda: bn.ContinuousBetaSplineSurface(np.zeros((5, 5, 3)), -np.ones((3, 3)), np.zeros((3, 3))), "alpha1 must be > 0"),
        # corner alphas fine, but the cubic Hermite with end slopes -4 dips below 0 between them
        (lambda: bn.ContinuousBetaSplineSurface(np.zeros((5, 5, 3)), np.full((3, 3), 0.2), np.zeros((3, 3)),
                                                interpolant=bn.Interpolant.hermite(1, -4.0)), r"beta1\(u, v\) must stay > 0 inside"),
        # delta is 12 at the corners but -1 at one: it must cross zero inside the patches there
        (lambda: bn.ContinuousBetaSplineSurface(np.zeros((5, 5, 3)), np.ones((3, 3)), np.diag([0.0, -13.0, 0.0])),
         "must not vanish inside a patch"),
        (lambda: bn.Interpolant.hermite(3), "order"),
        (lambda: bn.closed_curve(V[:2], beta1=1.0), "at least 3"),
        (lambda: bn.closed_curve(V, alpha1=np.ones(4)), "length 6"),
        (lambda: bn.UniformBetaSpline(np.array([["a", "b"]] * 4)), "numeric"),
    ],
    ids=lambda x: x if isinstance(x, str) else "",
)
def test_bad_construction_raises_value_error_naming_the_rule(make, match):
    with pytest.raises(ValueError, match=match):
        make()


@pytest.mark.parametrize("t", [-0.1, 3.0001, np.nan, np.inf])
def test_parameter_outside_domain_is_rejected_eagerly(t):
    c = bn.ContinuousBetaSpline(V, A1, A2)
    with pytest.raises(ValueError, match=r"domain \[0, 3.0\]"):
        c(np.array([0.5, t]))
    with pytest.raises(ValueError, match="domain"):
        c.derivative(np.array([t]), 1)


@pytest.mark.parametrize("t, match", [
    ("1.0", "must be numeric; got dtype <U3"),  # NumPy would read it as 1.0
    (np.array([1.0 + 1e-3j]), "must be real"),  # NumPy would drop the imaginary part
    (np.array([None]), "must be numeric; got dtype object"),
    ([0.5, "a"], "must be numeric"),
    (np.array([True, False]), "must be numeric; got booleans"),  # NumPy would read them as 1.0, 0.0
])
def test_parameters_must_be_real_numbers(t, match):
    c = bn.ContinuousBetaSpline(V, A1, A2)
    with pytest.raises(ValueError, match=f"^t {match}"):
        c(t)
    with pytest.raises(ValueError, match=f"^t {match}"):
        c.derivatives(t, 1, check=False)  # without the domain check too
    with pytest.raises(ValueError, match=f"^u {match}"):
        c.derivatives_at(np.array([0]), t, 1)
    with pytest.raises(ValueError, match=f"^t1 {match}"):
        c.arc_length(0.0, t)
    s = bn.UniformBetaSplineSurface(np.zeros((5, 5, 3)))
    with pytest.raises(ValueError, match=f"^tv {match}"):
        s(np.array([0.5]), t)


@pytest.mark.parametrize("order", [1.5, "1", True, -1, None])
def test_derivative_orders_must_be_integers_from_zero(order):
    c = bn.ContinuousBetaSpline(V, A1, A2)
    with pytest.raises(ValueError, match="derivative order must be an integer >= 0"):
        c.derivatives(np.array([0.5]), order)
    with pytest.raises(ValueError, match="derivative order must be an integer >= 0"):
        c.derivatives_at(np.array([0]), np.array([0.5]), order)
    s = bn.UniformBetaSplineSurface(np.zeros((5, 5, 3)))
    with pytest.raises(ValueError, match="order_v must be an integer >= 0"):
        s.partial(0.5, 0.5, 1, order)
    with pytest.raises(ValueError, match="quadrature order must be"):
        c.arc_length(order=order)


def test_integer_types_are_accepted_as_orders_and_parameters():
    c = bn.ContinuousBetaSpline(V, A1, A2)
    by_int = c.derivatives(np.array([1, 2]), np.int64(2))
    by_float = c.derivatives(np.array([1.0, 2.0]), 2)
    assert all(np.array_equal(a, b) for a, b in zip(by_int, by_float))


def test_other_bad_calls():
    c = bn.ContinuousBetaSpline(V, A1, A2)
    with pytest.raises(ValueError, match="order"):
        c.derivatives(np.array([0.5]), -1)
    with pytest.raises(ValueError, match="segment must lie"):
        c.derivatives_at(np.array([3]), np.array([0.5]), 1)
    with pytest.raises(ValueError, match="t0 <= t1"):
        c.arc_length(2.0, 1.0)
    with pytest.raises(ValueError, match="requirement"):
        bn.phantom_end(c, "curvature")
    with pytest.raises(ValueError, match="needs a target"):
        bn.phantom_end(c, "point")
    with pytest.raises(ValueError, match="shape"):
        bn.phantom_end(c, "point", np.ones(3))
    s = bn.UniformBetaSplineSurface(np.zeros((5, 5, 2)))
    with pytest.raises(ValueError, match="d = 3"):
        s.normal(0.5, 0.5)
    with pytest.raises(ValueError, match="domain"):
        s(np.array([2.5]), np.array([0.5]))


def test_float64_without_touching_global_state():
    assert not jax.config.jax_enable_x64
    c = bn.UniformBetaSpline(V, 1.2, 0.5)
    y = c(np.array([0.25, 1.5]))
    assert y.dtype == jnp.float64 and c.vertices.dtype == jnp.float64
    assert not jax.config.jax_enable_x64  # restored
    # inside the caller's own float32 jit the API refuses rather than silently degrading
    with pytest.raises(RuntimeError, match="enable_x64"):
        jax.jit(lambda t: c(t))(jnp.array([0.5]))
    # and it traces fine once the caller enables x64 around the transformation
    with jax.enable_x64(True):
        g = jax.jit(lambda cc, t: cc(t))(c, jnp.array([0.25, 1.5]))
        grad = jax.grad(lambda a: bn.ContinuousBetaSpline(V, a, A2)(jnp.array([1.5]))[0, 0])(jnp.asarray(A1))
    np.testing.assert_allclose(np.asarray(g), np.asarray(y), rtol=0, atol=1e-15)
    assert grad.shape == (4,) and np.isfinite(np.asarray(grad)).all()
    # alpha at joints 1 and 2 only influence t = 1.5 (segment 1)
    assert np.asarray(grad)[0] == 0 and np.asarray(grad)[3] == 0


def test_explicit_patch_and_segment_indices_are_checked():
    s = bn.UniformBetaSplineSurface(np.random.default_rng(1).normal(size=(5, 6, 3)))  # 2 x 3 patches
    for call, match in [
        (lambda: s.partial_at(2, 0, 0.5, 0.5), r"^p must lie in \[0, 1\]; got 2..2"),
        (lambda: s.partial_at(0, -1, 0.5, 0.5), r"^q must lie in \[0, 2\]; got -1..-1"),
        (lambda: s.partial_at(0.5, 0, 0.5, 0.5), "^p must be integer"),
        (lambda: s.partial_at(0, 0, 1.5, 0.5), r"^u must lie in the parameter domain \[0, 1.0\]"),
        (lambda: s.partial_at(0, 0, 0.5, "x"), "^v must be numeric"),
        (lambda: s.partial_at(np.array([0, 1]), 0, np.array([0.1, 0.2, 0.3]), 0.5), "^p, q, u and v must broadcast together"),
        (lambda: s(np.array([0.1, 0.2]), np.array([0.1, 0.2, 0.3])), r"^tu and tv must broadcast together; got shapes tu \(2,\), tv \(3,\)"),
        (lambda: bn.ContinuousBetaSpline(V, A1, A2).derivatives_at(np.array([0, 1]), np.array([0.1, 0.2, 0.3]), 1),
         "^segment and u must broadcast together"),
    ]:
        with pytest.raises(ValueError, match=match):
            call()
    # in range: the same point as the global parameters give
    np.testing.assert_allclose(s.partial_at(1, 2, 0.25, 0.5, 1, 0), s.partial(1.25, 2.5, 1, 0), rtol=1e-13)


@pytest.mark.parametrize("call, match", [
    (lambda: bn.uniform_basis(-1.0, 0.0, 0.5), r"^beta1 must be > 0; got -1.0$"),  # said once, no "(beta1 > 0 rule)"
    (lambda: bn.uniform_basis(1.0, -12.0, 0.5), r"^the basis: delta\(beta1, beta2\) = .* must not vanish"),
    (lambda: bn.uniform_basis(1.0, 0.0, 1.5), r"^u must lie in the parameter domain \[0, 1.0\]"),
    (lambda: bn.uniform_basis(1.0, np.nan, 0.5), "^beta2 must be finite"),
    (lambda: bn.uniform_basis("1", 0.0, 0.5), "^beta1 must be numeric"),
    (lambda: bn.uniform_coefficients(0.0, 1.0), r"^beta1 must be > 0"),
    (lambda: bn.uniform_coefficients(np.array([1.0, 2.0]), np.array([0.0, -2 * 8 - 4 * 4 - 4 * 2 - 2.0])), "must not vanish"),
    (lambda: bn.delta("1", 0.0), "^beta1 must be numeric"),
    (lambda: bn.naive_basis_coefficients(np.ones(3), np.ones(3)), r"^alpha1 must have the five joints .* got shape \(3,\)"),
    (lambda: bn.naive_basis_coefficients(np.ones(5), np.array(["1"] * 5)), "^alpha2 must be numeric"),
])
def test_basis_functions_check_concrete_shape_parameters(call, match):
    """Called directly (not traced), the basis functions hold to the rules the curves check
    at construction: before, beta1 <= 0 and delta = 0 gave infinities and u > 1 extrapolated."""
    with pytest.raises(ValueError, match=match):
        call()


def test_basis_functions_still_trace_and_sum_to_one():
    w = jax.jit(lambda b1, b2, u: bn.uniform_basis(b1, b2, u))(1.5, 2.0, jnp.linspace(0.0, 1.0, 5))
    np.testing.assert_allclose(np.asarray(w).sum(axis=-1), 1.0, rtol=1e-6)


def test_surface_construction_checks_the_shape_parameters_it_evaluates():
    """The construction check's NumPy grid of beta1, beta2 is shape_parameters at the grid
    points (a non-affine interpolant, so u and v are not interchangeable)."""
    from betaverify.numeric.surfaces import PATCH_GRID, _patch_grid_betas

    rng = np.random.default_rng(8)
    a1, a2 = rng.uniform(1.0, 2.0, (4, 3)), rng.uniform(0.0, 3.0, (4, 3))
    h = bn.Interpolant.hermite(1, 0.3)
    surf = bn.ContinuousBetaSplineSurface(rng.normal(size=(6, 5, 3)), a1, a2, interpolant=h)
    g = np.linspace(0.0, 1.0, PATCH_GRID)
    p, q, u, v = np.meshgrid(np.arange(3), np.arange(2), g, g, indexing="ij")
    for got, want in zip(_patch_grid_betas(h, a1, a2), surf.shape_parameters(p, q, u, v), strict=True):
        np.testing.assert_allclose(got, np.asarray(want), rtol=1e-14, atol=1e-14)
    swapped = _patch_grid_betas(h, a1, a2)[0].swapaxes(-1, -2)
    assert np.abs(swapped - np.asarray(surf.shape_parameters(p, q, u, v)[0])).max() > 1e-3
