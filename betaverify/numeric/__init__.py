"""Numeric Beta-splines in JAX, float64: curves, surfaces, end conditions, G2 residuals.

Example (a doctest, run by ``tests/test_numeric_example.py``)::

    >>> import numpy as np
    >>> from betaverify.numeric import ContinuousBetaSpline, UniformBetaSpline, joint_continuity
    >>> v = np.array([[0, 0], [1, 2], [3, 3], [4, 1], [6, 0], [7, 2]], dtype=float)
    >>> curve = UniformBetaSpline(v, beta1=1.0, beta2=0.0)  # beta1 = 1, beta2 = 0: the cubic B-spline
    >>> curve.num_segments, curve(np.array([0.0, 1.5, 3.0])).shape  # t in [0, n - 3]
    (3, (3, 2))
    >>> [round(x, 6) for x in curve(np.array([0.0]))[0].tolist()]  # (V0 + 4 V1 + V2) / 6
    [1.166667, 1.833333]
    >>> shaped = ContinuousBetaSpline(v, alpha1=[1, 2, 1, 1], alpha2=[0, 8, 0, 0])  # per joint
    >>> point, first, second = shaped.derivatives(np.array([1.5]), 2)
    >>> round(float(shaped.curvature(np.array([1.5]))[0]), 6)
    0.331645
    >>> bool(np.abs(joint_continuity(shaped).curvature_jump).max() < 1e-12)  # G2 joints (BB83 P4)
    True

Public API:

- curves: :class:`UniformBetaSpline` (BB83 §4, E9/E17), :class:`ContinuousBetaSpline`
  (BB83 §5, E26 shape interpolation, pluggable :class:`Interpolant`),
  :class:`NaiveBetaSpline` (BB83 §6, the P6 system per basis function);
- surfaces: :class:`UniformBetaSplineSurface` (E18-E20),
  :class:`ContinuousBetaSplineSurface` (E28 corner alphas);
- end conditions (BB83 §5.5): :func:`double_end`, :func:`triple_end`,
  :func:`phantom_end`, :func:`closed_curve` (and :func:`shaped_curve`, the curve of a fit);
- continuity: :func:`joint_continuity`, :func:`surface_joint_continuity`.

Every basis formula is generated from :mod:`betaverify.symbolic` (lambdified exact
coefficients); nothing is typed in from the papers.

Bad input raises ``ValueError`` naming the value and the rule: NaN/inf, ``beta1 <= 0``,
``delta = 0``, wrong shapes, too few vertices, parameters outside the domain or not real
numbers (a string, a boolean or a complex value, which NumPy would convert silently), derivative
orders that are not integers ``>= 0``. Inside the caller's own ``jit`` values cannot be
checked; curves and surfaces are validated when they are constructed.

Float64: the package does not touch JAX's global ``jax_enable_x64``. Public
constructors and methods run inside ``jax.enable_x64(True)`` and return float64
arrays; to ``jit``/``grad`` through them yourself, do it inside
``with jax.enable_x64(True):`` (calling them on traced values with x64 off raises
``RuntimeError`` rather than silently computing in float32).

Large evaluations: under glibc's defaults every output array over 32 MB (2 million 2-D
points) that a call allocates is memory new to the process, which the operating system
faults in and zeroes page by page as it is written, and so are smaller ones when a call's
outputs and temporaries together pass glibc's trim threshold (a loop of
``derivatives(t, 1)`` on 10^6 points in a new process); for sorted ``t`` at 10^7 points that
took longer than the evaluation itself (``reports/bench.md``). Evaluating repeatedly, pass
the previous result as ``out=`` (its buffers are reused), or call
:func:`retain_freed_memory` once, before the first JAX computation, so that glibc keeps
freed memory for reuse (process-wide; the package sets nothing itself);
:data:`GLIBC_REUSE_TUNABLES` makes the same choice through the environment at process
start. Where the process must give freed memory back, :data:`GLIBC_HUGEPAGE_TUNABLES`
still has new pages faulted in, but 2 MB at a time.
"""

from .basis import Interpolant, delta, naive_basis_coefficients, uniform_basis, uniform_coefficients
from .continuity import JointResiduals, joint_continuity, surface_joint_continuity
from .curves import AbstractBetaSpline, ContinuousBetaSpline, NaiveBetaSpline, UniformBetaSpline, taylor
from .end_conditions import closed_curve, double_end, phantom_end, shaped_curve, triple_end
from .memory import GLIBC_HUGEPAGE_TUNABLES, GLIBC_REUSE_TUNABLES, retain_freed_memory
from .surfaces import AbstractBetaSplineSurface, ContinuousBetaSplineSurface, UniformBetaSplineSurface

__all__ = [
    "AbstractBetaSpline",
    "AbstractBetaSplineSurface",
    "ContinuousBetaSpline",
    "ContinuousBetaSplineSurface",
    "GLIBC_HUGEPAGE_TUNABLES",
    "GLIBC_REUSE_TUNABLES",
    "Interpolant",
    "JointResiduals",
    "NaiveBetaSpline",
    "UniformBetaSpline",
    "UniformBetaSplineSurface",
    "closed_curve",
    "delta",
    "double_end",
    "joint_continuity",
    "naive_basis_coefficients",
    "phantom_end",
    "retain_freed_memory",
    "shaped_curve",
    "surface_joint_continuity",
    "taylor",
    "triple_end",
    "uniform_basis",
    "uniform_coefficients",
]
