"""Numeric Beta-splines in JAX, float64: curves, surfaces, end conditions, G2 residuals.

Public API:

- curves: :class:`UniformBetaSpline` (BB83 §4, E9/E17), :class:`ContinuousBetaSpline`
  (BB83 §5, E26 shape interpolation, pluggable :class:`Interpolant`),
  :class:`NaiveBetaSpline` (BB83 §6, the P6 system per basis function);
- surfaces: :class:`UniformBetaSplineSurface` (E18-E20),
  :class:`ContinuousBetaSplineSurface` (E28 corner alphas);
- end conditions (BB83 §5.5): :func:`double_end`, :func:`triple_end`,
  :func:`phantom_end`, :func:`closed_curve`;
- continuity: :func:`joint_continuity`, :func:`surface_joint_continuity`.

Every basis formula is generated from :mod:`betaverify.symbolic` (lambdified exact
coefficients); nothing is typed in from the papers.

Float64: the package does not touch JAX's global ``jax_enable_x64``. Public
constructors and methods run inside ``jax.enable_x64(True)`` and return float64
arrays; to ``jit``/``grad`` through them yourself, do it inside
``with jax.enable_x64(True):`` (calling them on traced values with x64 off raises
``RuntimeError`` rather than silently computing in float32).

Large evaluations: under glibc's defaults every output array over 32 MB (2 million 2-D
points) that a call allocates, and sometimes smaller ones, is memory new to the process,
which the operating system faults in and zeroes page by page as it is written; for
sorted ``t`` at 10^7 points that took longer than the evaluation itself
(``reports/bench.md``). Evaluating repeatedly, pass the previous result as ``out=``
(its buffers are reused), or start the process with ``GLIBC_TUNABLES`` set to
:data:`GLIBC_REUSE_TUNABLES` so that glibc keeps freed memory for reuse (process-wide;
the package sets nothing). Where the process must give freed memory back,
:data:`GLIBC_HUGEPAGE_TUNABLES` still has new pages faulted in, but 2 MB at a time.
"""

from .basis import Interpolant, delta, naive_basis_coefficients, uniform_basis, uniform_coefficients
from .continuity import JointResiduals, joint_continuity, surface_joint_continuity
from .curves import AbstractBetaSpline, ContinuousBetaSpline, NaiveBetaSpline, UniformBetaSpline, taylor
from .end_conditions import closed_curve, double_end, phantom_end, triple_end
from .surfaces import AbstractBetaSplineSurface, ContinuousBetaSplineSurface, UniformBetaSplineSurface

#: ``GLIBC_TUNABLES`` under which glibc reuses freed memory instead of mapping large blocks
#: afresh: one malloc arena (XLA allocates outputs on its worker threads, whose arenas map
#: every block over 64 MB afresh whatever the thresholds), and mmap and trim thresholds of
#: 4 GB. Read by glibc at process start, for the whole process; measured in
#: ``experiments/bench_eval.py``.
GLIBC_REUSE_TUNABLES = "glibc.malloc.arena_max=1:glibc.malloc.mmap_threshold=4294967296:glibc.malloc.trim_threshold=4294967296"

#: ``GLIBC_TUNABLES`` under which glibc advises transparent huge pages for the blocks it
#: maps (glibc 2.35 and later, with the kernel's THP mode ``madvise`` or ``always``): fresh
#: outputs stay new memory, given back when freed, but are faulted in 2 MB at a time rather
#: than 4 KB. Read at process start; measured in ``experiments/bench_eval.py``.
GLIBC_HUGEPAGE_TUNABLES = "glibc.malloc.hugetlb=1"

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
    "surface_joint_continuity",
    "taylor",
    "triple_end",
    "uniform_basis",
    "uniform_coefficients",
]
