"""``betaverify fit``: fit shape parameters to sampled data.

    betaverify fit SAMPLES --vertices N|VERTICES [--closed] [--params T]
                   [--uniform | --beta2-only] [--fit-vertices] [--smooth LAMBDA]
                   [--solver lm|gn|dogleg] [--max-steps K] [--out fit.json] [--plot fit.png]
    betaverify fit SAMPLES... --vertices N --out-dir DIR [--keep-going] [--scheduler ADDRESS] [...]

SAMPLES is a table (``.csv``/``.txt``/``.dat``/``.tsv``, ``.json`` or ``.npy``; one point
per row, ``d >= 1`` coordinates) or an ``.svg`` file with one path, sampled at
``--svg-samples`` points equally spaced in arc length (:mod:`betaverify.fit.io`). A path
closed by ``Z`` is fitted as a closed curve. ``--vertices`` is a count ``N`` (the start
is the least-squares cubic B-spline of the samples at chord length,
:func:`betaverify.fit.start.initial_polygon`) or a table of control vertices.
``--closed`` fits a closed curve (BB83 §5.5): the ``N`` vertices wrap, the seam is a G2
joint like the others.

Output. The result files come first: ``--out`` writes every field of the result as
JSON (:meth:`~betaverify.fit.FitResult.to_json`; ``betaverify render fit.json`` draws
exactly that curve), ``--plot`` a PNG; both are checked before the fit and written
whole or not at all (a temporary file renamed into place), before anything is printed,
so a closed standard output (``| head -1``) loses nothing. Then a summary goes to
standard output; progress (per chunk of solver steps) goes to stderr on a terminal only.

Many curves. Several SAMPLES, a folder (its table and ``.svg`` files, in name order) or a
glob pattern (expanded here when the shell did not) fit one curve per file in this one
process, with the same options (an ``.svg`` path closed by ``Z`` is fitted closed):
curves in the same size bucket share every compiled program (:mod:`betaverify.fit.many`).
Each result is written to ``--out-dir`` as ``<file name>.fit.json`` as soon as it is
fitted (whole or not at all), and one summary line per file is printed. A file that
cannot be read or fitted stops the run (exit 2, naming the file; the results already
written stay), or with ``--keep-going`` is reported on stderr and skipped (exit 1 at the
end). A closed standard output stops the summary lines, not the fits. ``--scheduler
ADDRESS`` fits them on a Dask cluster instead, one task per size bucket
(:mod:`betaverify.fit.distributed`; ``local:N`` starts ``N`` worker processes on this
machine); the results are written in the order the tasks finish, and every file is read
before the first task is sent (so a bad file stops the run before any fit).

Exit codes: 0 when the fit met its convergence tests (a remark is printed when the
step limit was reached with the cost stalled), 1 when it did not (the message says what
to change; the files are still written), 2 for bad input, raised as
:class:`~betaverify.fit.FitError` (a ``ValueError``) with a one-line message, before any
file is written; a fit whose result is not finite is such an error too.

Ctrl-C stops the fit at once (exit 130), however long the solver's current chunk of
steps runs: the fit runs in a worker thread and the main thread, which receives the
interrupt, ends the process without waiting for it (nothing has been written yet, so
no partial file is left). The samples are padded to a size bucket
(:func:`betaverify.fit.core.sample_bucket`), so a fit of another size in the same
bucket reuses the compiled programs.

Compiled solvers are cached on disk (``$BETAVERIFY_JAX_CACHE``, default
``~/.cache/betaverify/jax``; set it to ``off`` to disable), and so are the traced
programs (its ``programs/`` folder), so only the first run for a given problem shape
pays for tracing and compiling.
"""

from __future__ import annotations

import dataclasses
import glob
import os
import sys
import threading
from pathlib import Path

from ..files import check_destination
from ..tables import decimal

__all__ = ["add_parser", "enable_compilation_cache", "run"]

_SOLVERS = {"lm": "levenberg-marquardt", "gn": "gauss-newton", "dogleg": "dogleg"}


def enable_compilation_cache(path: str | os.PathLike | None = None) -> str | None:
    """Turn on JAX's persistent compilation cache and, in its ``programs`` subfolder, the store
    of exported fit programs (:mod:`betaverify.fit.programs`); returns the folder, or ``None``
    if disabled."""
    import jax

    folder = path or os.environ.get("BETAVERIFY_JAX_CACHE") or str(Path.home() / ".cache" / "betaverify" / "jax")
    if str(folder).lower() in ("off", "0", "none", ""):
        return None
    try:
        Path(folder).mkdir(parents=True, exist_ok=True)
        jax.config.update("jax_compilation_cache_dir", str(folder))
        jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    except (OSError, AttributeError):
        return None
    from . import programs

    programs.enable(Path(folder) / "programs")
    return str(folder)


#: The files a folder given as SAMPLES contributes.
SAMPLE_SUFFIXES = (".csv", ".txt", ".dat", ".tsv", ".json", ".npy", ".svg")


def _expand(items: list[str]) -> tuple[list[Path], bool]:
    """The sample files of SAMPLES and whether they are several (module docstring, "Many
    curves"): folders give their files of :data:`SAMPLE_SUFFIXES`, a pattern that is not a
    file name gives its matches, both in name order.

    Raises:
        FitError: a folder without sample files, a pattern that matches none, or two files
            whose results would have the same name.
    """
    from .options import FitError

    files: list[Path] = []
    many = len(items) > 1
    for item in items:
        path = Path(item)
        if path.is_dir():
            found = sorted(f for f in path.iterdir() if f.is_file() and f.suffix.lower() in SAMPLE_SUFFIXES)
            if not found:
                raise FitError(f"{item}: no sample files ({', '.join(SAMPLE_SUFFIXES)}) in this folder")
            files += found
            many = True
        elif not path.exists() and any(c in item for c in "*?["):
            found = sorted(Path(f) for f in glob.glob(item) if Path(f).is_file())
            if not found:
                raise FitError(f"{item}: the pattern matches no file")
            files += found
            many = True
        else:
            files.append(path)
    seen: dict[str, Path] = {}
    for f in files:
        if f.name in seen and seen[f.name].resolve() != f.resolve():
            raise FitError(f"{seen[f.name]} and {f} would both be written as {f.name}.fit.json; rename one")
        seen[f.name] = f
    return files, many


def _run_many(args, files: list[Path], anchor: float) -> int:
    """``betaverify fit`` over several sample files (module docstring, "Many curves")."""
    from .io import load_points, load_samples, write_json
    from .many import fit_many
    from .options import FitError, FitOptions

    for option in ("out", "plot", "params"):
        if getattr(args, option):
            raise FitError(f"--{option} takes one file; with several sample files, results go to --out-dir "
                           "(and parameters are estimated)")
    if not args.out_dir:
        raise FitError("several sample files need --out-dir DIR for their results")
    out_dir = Path(args.out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise FitError(f"--out-dir {out_dir}: not a folder")
    if not out_dir.parent.is_dir():
        raise FitError(f"--out-dir {out_dir}: its folder {out_dir.parent} does not exist")
    out_dir.mkdir(exist_ok=True)
    vertices = args.vertices if isinstance(args.vertices, int) else load_points(args.vertices, what="vertices")
    mode = "uniform" if args.uniform else "beta2" if args.beta2_only else "continuous"
    base = FitOptions(mode=mode, closed=args.closed, fit_vertices=args.fit_vertices, smooth=args.smooth,
                      vertex_anchor=anchor, solver=_SOLVERS[args.solver], max_steps=args.max_steps)
    loaded: list[Path] = []  # the files fit_many is given, in its order
    skipped: list[str] = []

    def skip(path: Path, error: Exception) -> None:
        if not args.keep_going:
            raise FitError(f"{path}: {error}") from None
        skipped.append(str(path))
        print(f"betaverify: skipped {path}: {error}", file=sys.stderr)

    def problems():
        for path in files:
            try:
                dim = None if isinstance(vertices, int) else vertices.shape[1]
                samples, closed_path = load_samples(path, dim=dim, count=args.svg_samples)
            except (FitError, ValueError) as exc:
                skip(path, exc)
                continue
            loaded.append(path)
            options = base if not closed_path or base.closed else dataclasses.replace(base, closed=True)
            yield vertices, samples, None, options

    failed = 0
    stdout_open = True

    def say(line: str) -> None:
        """A summary line; a closed standard output (``| head -1``) stops the lines, not the fits."""
        nonlocal stdout_open
        if not stdout_open:
            return
        try:
            print(line, flush=True)
        except BrokenPipeError:
            stdout_open = False
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())

    def fitted():
        if not args.scheduler:
            return fit_many(problems(), errors="keep")
        from .distributed import fit_distributed

        return fit_distributed(problems(), scheduler=args.scheduler, errors="keep")

    def work():
        nonlocal failed
        for index, result in fitted():
            path = loaded[index]
            if isinstance(result, FitError):
                skip(path, result)
                continue
            try:
                write_json(out_dir / f"{path.name}.fit.json", result, samples_file=str(path),
                           **({"vertex_count": vertices} if isinstance(vertices, int) else {"vertices_file": args.vertices}))
            except OSError as err:
                raise FitError(f"cannot write {out_dir / (path.name + '.fit.json')}: {err.strerror or err}") from None
            failed += not result.converged
            verdict = "converged" if result.converged else "NOT converged"
            say(f"{path}: {verdict} ({result.termination}); rms {result.rms:.6g}, {result.iterations} iterations")

    enable_compilation_cache()
    _interruptible(work)
    say(f"fitted {len(files) - len(skipped)} of {len(files)} files into {out_dir}"
        + (f"; {failed} not converged" if failed else "") + (f"; {len(skipped)} skipped" if skipped else ""))
    return 1 if failed or skipped else 0


def _interruptible(work):
    """``work()`` in a worker thread, the main thread waiting for it; on Ctrl-C the process
    ends at once with exit code 130 (module docstring). A compiled solver chunk does not
    return to Python until it is done (minutes on a large fit), so an interrupt raised in
    the thread that runs it would wait that long; the waiting main thread gets it at once.
    """
    outcome: dict = {}

    def target():
        try:
            outcome["value"] = work()
        except BaseException as exc:  # re-raised in the main thread, as if work() ran there
            outcome["error"] = exc

    worker = threading.Thread(target=target, name="betaverify-fit", daemon=True)
    worker.start()
    try:
        while worker.is_alive():
            worker.join(0.05)
    except KeyboardInterrupt:
        sys.stderr.write(("\r\x1b[K" if sys.stderr.isatty() else "") + "betaverify: interrupted\n")
        sys.stderr.flush()
        sys.stdout.flush()
        # Not a normal exit: interpreter shutdown would wait for, or tear JAX down under, the
        # chunk still running in the worker. No file has been written at this point.
        os._exit(130)
    if "error" in outcome:
        raise outcome["error"]
    return outcome["value"]


def _count_or_file(text: str) -> int | str:
    """``--vertices``: a positive integer count, or a file name."""
    stripped = text.strip()
    if stripped.isdigit() and stripped.isascii():
        return int(stripped)
    return text


def add_parser(subparsers):
    """Add the ``fit`` subcommand to ``subparsers`` and return its parser."""
    p = subparsers.add_parser(
        "fit", help="fit shape parameters (alphas) to sampled points",
        description="Fit a Beta-spline to sampled points: per-joint shape parameters alpha1, alpha2 (BB83 E26), "
                    "or one beta1, beta2, and optionally the control vertices. The start needs no polygon: "
                    "'--vertices 10' begins from a least-squares cubic B-spline of the samples.")
    p.add_argument("samples", nargs="+", metavar="SAMPLES",
                   help="sample points: a table (.csv/.txt/.dat/.tsv, .json, .npy; one point per row, comma, semicolon "
                        "or whitespace separated) or an .svg file with one path; several files, folders or glob "
                        "patterns fit one curve each (with --out-dir)")
    p.add_argument("--vertices", required=True, type=_count_or_file, metavar="N|FILE",
                   help="number of control vertices (start from the samples alone) or a file of vertices")
    p.add_argument("--closed", action="store_true", help="fit a closed curve (the vertices wrap; BB83 5.5); "
                                                         "implied by an SVG path that ends with Z")
    p.add_argument("--params", metavar="T", help="sample parameters t_k in [0, n-3] (closed: [0, n]); default: estimated")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--uniform", action="store_true", help="one beta1, beta2 for the whole curve")
    mode.add_argument("--beta2-only", action="store_true", help="beta1 = 1, per-joint tension (Beta2-spline)")
    p.add_argument("--fit-vertices", action="store_true", help="also fit the control vertices")
    p.add_argument("--smooth", type=decimal, default=0.0, metavar="LAMBDA", help="penalty on neighbouring alpha differences")
    p.add_argument("--vertex-anchor", type=decimal, default=None, metavar="RHO",
                   help="with --fit-vertices: relative pull of each vertex towards its start (default 1e-6; 0 = off)")
    p.add_argument("--solver", choices=sorted(_SOLVERS), default="lm", help="optimistix solver (default lm)")
    p.add_argument("--max-steps", type=int, default=200, help="solver steps per solve (default 200)")
    p.add_argument("--svg-samples", type=int, default=400, metavar="K", help="points taken from an .svg path (default 400)")
    p.add_argument("--out", metavar="FILE", help="write the result as JSON")
    p.add_argument("--plot", metavar="FILE", help="write a PNG of samples, curve, polygon and alphas")
    p.add_argument("--out-dir", metavar="DIR", help="with several sample files: write DIR/<file name>.fit.json for each")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="with several sample files: fit them on a Dask cluster, one task per size bucket "
                        "(tcp://host:8786, or local[:N] for N worker processes here; needs betaverify[dask])")
    p.add_argument("--keep-going", action="store_true",
                   help="with several sample files: skip a file that cannot be fitted (named on stderr; exit 1)")
    p.set_defaults(run=run)
    return p


def run(args) -> int:
    """Run ``betaverify fit`` with parsed ``args``; see the module docstring."""
    # Here, not at the top: importing the solver imports JAX (seconds), which the
    # other commands, whose parsers include this one, should not pay for.
    from .core import fit_shape
    from .io import load_params, load_points, load_samples, plot_fit, write_json
    from .options import TERMINATIONS, FitError, FitOptions

    if not (args.smooth >= 0) or args.smooth == float("inf"):
        raise FitError(f"--smooth must be finite and >= 0; got {args.smooth}")
    if args.max_steps < 1:
        raise FitError(f"--max-steps must be >= 1; got {args.max_steps}")
    if args.svg_samples < 2:
        raise FitError(f"--svg-samples must be >= 2; got {args.svg_samples}")
    anchor = FitOptions.vertex_anchor if args.vertex_anchor is None else args.vertex_anchor
    if not (anchor >= 0) or anchor == float("inf"):
        raise FitError(f"--vertex-anchor must be finite and >= 0; got {anchor}")
    files, many = _expand(args.samples)
    if many:
        return _run_many(args, files, anchor)
    if args.out_dir or args.keep_going or args.scheduler:
        raise FitError("--out-dir, --keep-going and --scheduler are for several sample files (or a folder, or a "
                       "pattern); for one, use --out")
    args.samples = str(files[0])
    # Before the fit, which can take minutes: a wrong folder should not cost the run.
    for option, path, suffixes in (("--out", args.out, (".json",)), ("--plot", args.plot, (".png",))):
        if path:
            check_destination(option, path, suffixes)
    if isinstance(args.vertices, int):
        vertices = args.vertices
        samples, closed_path = load_samples(args.samples, count=args.svg_samples)
    else:
        vertices = load_points(args.vertices, what="vertices")
        samples, closed_path = load_samples(args.samples, dim=vertices.shape[1], count=args.svg_samples)
    closed = bool(args.closed or closed_path)
    params = load_params(args.params, samples.shape[0]) if args.params else None
    mode = "uniform" if args.uniform else "beta2" if args.beta2_only else "continuous"
    options = FitOptions(mode=mode, closed=closed, fit_vertices=args.fit_vertices, smooth=args.smooth,
                         vertex_anchor=anchor, solver=_SOLVERS[args.solver], max_steps=args.max_steps)
    tty = sys.stderr.isatty()

    def progress(stage, cost):
        sys.stderr.write(f"\r\x1b[Kfit: {stage}: cost {cost:.6g}")
        sys.stderr.flush()

    enable_compilation_cache()
    try:
        result = _interruptible(lambda: fit_shape(vertices, samples, params, options=options,
                                                  progress=progress if tty else None))
    finally:
        if tty:
            sys.stderr.write("\r\x1b[K")
    source = {"samples_file": str(args.samples),
              "vertices_file" if not isinstance(args.vertices, int) else "vertex_count": args.vertices}
    writes = (
        (args.out, lambda: write_json(args.out, result, **source)),
        (args.plot, lambda: plot_fit(args.plot, result, samples)),
    )
    for path, write in writes:
        if path:
            try:
                write()
            except OSError as err:
                raise FitError(f"cannot write {path}: {err.strerror or err}") from None
    shape = f"{mode}{', closed' if closed else ''}"
    verdict = "converged" if result.converged else "NOT converged"
    print(f"fit {shape}: {verdict} ({result.termination}: {result.status}); rms {result.rms:.6g}, "
          f"max residual {result.max_residual:.6g}, {result.iterations} iterations")
    if result.remark:
        print(f"  remark: {result.remark}; if the alphas matter, --smooth or --max-steps may settle them")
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
    if not result.converged:
        print(f"  not converged: {TERMINATIONS[result.termination][1]}; try --smooth (e.g. 0.1: it holds "
              "neighbouring alphas together where the data leave them free), a larger --max-steps, or fewer "
              "unknowns (fewer --vertices, --uniform, --beta2-only)", file=sys.stderr)
    return 0 if result.converged else 1
