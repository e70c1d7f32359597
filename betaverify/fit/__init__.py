"""Fitting Beta-spline shape parameters to sampled data with optimistix.

Public API:

- :func:`fit_shape` with :class:`FitOptions` -> :class:`FitResult` (one curve;
  parameters ``t`` given or estimated), :class:`FitError` for bad or
  underdetermined input (raised before solving);
- :func:`fit_batch` -> :class:`BatchFitResult` (many same-shaped curves, vmapped,
  sharded over devices);
- :func:`chord_length_parameters`;
- :class:`BandedCholesky`, the lineax solver for the banded normal equations;
- I/O for the ``fit`` command: :func:`load_points`, :func:`load_params`,
  :func:`write_json`, :func:`plot_fit`, :func:`draw_fit`.
"""

from .banded import BandedCholesky
from .batch import BatchFitResult, fit_batch
from .core import FitError, FitOptions, FitResult, chord_length_parameters, fit_shape
from .io import draw_fit, load_params, load_points, plot_fit, write_json

__all__ = [
    "BandedCholesky",
    "BatchFitResult",
    "FitError",
    "FitOptions",
    "FitResult",
    "chord_length_parameters",
    "draw_fit",
    "fit_batch",
    "fit_shape",
    "load_params",
    "load_points",
    "plot_fit",
    "write_json",
]
