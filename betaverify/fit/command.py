"""``betaverify fit``: fit shape parameters to sampled data.

    betaverify fit SAMPLES --vertices VERTICES [--params T] [--uniform | --beta2-only]
                   [--fit-vertices] [--smooth LAMBDA] [--solver lm|gn|dogleg]
                   [--out fit.json] [--plot fit.png]

SAMPLES, VERTICES and T are ``.csv``, ``.json`` or ``.npy`` files
(:mod:`betaverify.fit.io`). Prints a summary; ``--out`` writes every field of the
result as JSON (a ``.json`` file), ``--plot`` a PNG (a ``.png`` file); both are checked
before the fit and written whole or not at all. Progress (per solve stage) goes to stderr on a
terminal only. Bad input raises :class:`~betaverify.fit.core.FitError` (a
``ValueError``) with a one-line message; the top-level CLI turns it into exit
code 2. Returns 0 when the solver converged, 1 when it did not (the result is
still written).

Compiled solvers are cached on disk (``$BETAVERIFY_JAX_CACHE``, default
``~/.cache/betaverify/jax``; set it to ``off`` to disable), so only the first run
for a given problem shape pays the compile time.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from ..files import check_destination
from ..tables import decimal

__all__ = ["add_parser", "enable_compilation_cache", "run"]

_SOLVERS = {"lm": "levenberg-marquardt", "gn": "gauss-newton", "dogleg": "dogleg"}


def enable_compilation_cache(path: str | os.PathLike | None = None) -> str | None:
    """Turn on JAX's persistent compilation cache (returns the folder, or ``None`` if disabled)."""
    import jax

    folder = path or os.environ.get("BETAVERIFY_JAX_CACHE") or str(Path.home() / ".cache" / "betaverify" / "jax")
    if str(folder).lower() in ("off", "0", "none", ""):
        return None
    try:
        Path(folder).mkdir(parents=True, exist_ok=True)
        jax.config.update("jax_compilation_cache_dir", str(folder))
        jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.5)
    except (OSError, AttributeError):
        return None
    return str(folder)


def add_parser(subparsers):
    """Add the ``fit`` subcommand to ``subparsers`` and return its parser."""
    p = subparsers.add_parser("fit", help="fit shape parameters (alphas) to sampled points", description="Fit shape parameters (alphas, or one beta1, beta2) of a Beta-spline to sampled points.")
    p.add_argument("samples", help="sample points (.csv, .json or .npy), one point per row")
    p.add_argument("--vertices", required=True, help="control vertices (.csv, .json or .npy)")
    p.add_argument("--params", metavar="T", help="sample parameters t_k in [0, n-3]; default: estimated")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--uniform", action="store_true", help="one beta1, beta2 for the whole curve")
    mode.add_argument("--beta2-only", action="store_true", help="beta1 = 1, per-joint tension (Beta2-spline)")
    p.add_argument("--fit-vertices", action="store_true", help="also fit the control vertices")
    p.add_argument("--smooth", type=decimal, default=0.0, metavar="LAMBDA", help="penalty on neighbouring alpha differences")
    p.add_argument("--solver", choices=sorted(_SOLVERS), default="lm", help="optimistix solver (default lm)")
    p.add_argument("--max-steps", type=int, default=200, help="solver steps per solve")
    p.add_argument("--out", metavar="FILE", help="write the result as JSON")
    p.add_argument("--plot", metavar="FILE", help="write a PNG of samples, curve, polygon and alphas")
    p.set_defaults(run=run)
    return p


def run(args) -> int:
    """Run ``betaverify fit`` with parsed ``args``; see the module docstring."""
    # Here, not at the top: importing the solver imports JAX (seconds), which the
    # other commands, whose parsers include this one, should not pay for.
    from .core import FitError, FitOptions, fit_shape
    from .io import load_params, load_points, plot_fit, write_json

    if not (args.smooth >= 0) or args.smooth == float("inf"):
        raise FitError(f"--smooth must be finite and >= 0; got {args.smooth}")
    if args.max_steps < 1:
        raise FitError(f"--max-steps must be >= 1; got {args.max_steps}")
    # Before the fit, which can take minutes: a wrong folder should not cost the run.
    for option, path, suffixes in (("--out", args.out, (".json",)), ("--plot", args.plot, (".png",))):
        if path:
            check_destination(option, path, suffixes)
    vertices = load_points(args.vertices, what="vertices")
    samples = load_points(args.samples, dim=vertices.shape[1], what="samples")
    params = load_params(args.params, samples.shape[0]) if args.params else None
    mode = "uniform" if args.uniform else "beta2" if args.beta2_only else "continuous"
    options = FitOptions(
        mode=mode, fit_vertices=args.fit_vertices, smooth=args.smooth, solver=_SOLVERS[args.solver], max_steps=args.max_steps
    )
    tty = sys.stderr.isatty()

    def progress(stage, cost):
        sys.stderr.write(f"\r\x1b[Kfit: {stage}: cost {cost:.6g}")
        sys.stderr.flush()

    enable_compilation_cache()
    result = fit_shape(vertices, samples, params, options=options, progress=progress if tty else None)
    if tty:
        sys.stderr.write("\r\x1b[K")
    print(
        f"fit {mode}: {'converged' if result.converged else 'NOT converged'} ({result.status}); "
        f"rms {result.rms:.6g}, max residual {result.max_residual:.6g}, {result.iterations} iterations"
    )
    se = result.standard_errors
    for j in range(result.alpha1.size):
        a1 = f"alpha1 {result.alpha1[j]:.10g}" + (f" +- {se['alpha1'][min(j, se['alpha1'].size - 1)]:.2g}" if se and "alpha1" in se else "")
        if j in result.at_bound or (result.options.mode == "uniform" and result.at_bound):
            a2 = "alpha2 0 (on its bound, KKT-checked)"
        else:
            a2 = f"alpha2 {result.alpha2[j]:.10g}" + (f" +- {se['alpha2'][min(j, se['alpha2'].size - 1)]:.2g}" if se else "")
        print(f"  joint {j}: {a1}, {a2}")
    if se is None and result.standard_error_note:
        print(f"  (no standard errors: {result.standard_error_note})")
    writes = (
        (args.out, lambda: write_json(args.out, result, samples_file=str(args.samples), vertices_file=str(args.vertices))),
        (args.plot, lambda: plot_fit(args.plot, result, samples)),
    )
    for path, write in writes:
        if path:
            try:
                write()
            except OSError as err:
                raise FitError(f"cannot write {path}: {err.strerror or err}") from None
    return 0 if result.converged else 1
