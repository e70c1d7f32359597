"""Figures of the reports, produced by code in ``experiments/``.

A module ``experiments/figures_*.py`` registers figures with :func:`figure`;
``betaverify report`` collects them by path (as claims are collected),
renders each to ``reports/figures/<name>.png`` and shows it in the paper's
report next to the claim it illustrates, with its caption.

Rendering is deterministic: matplotlib's Agg backend, a fixed size and dpi,
no timestamps or software name in the PNG metadata, and any randomness from
a seeded generator, so regenerating gives identical bytes.
"""

from __future__ import annotations

import importlib.util
import io
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["Figure", "collect_figures", "figure", "render_png"]

FIGURE_GLOB = "figures_*.py"


@dataclass(frozen=True)
class Figure:
    """One figure of a report.

    Attributes:
        name: file stem, ``reports/figures/<name>.png``; unique.
        paper: ``"BB83"``, ``"BD85"`` or ``"BEYOND"``.
        section: the paper's section it belongs to.
        claim: the claim id it illustrates (shown next to it), or ``""``.
        caption: what the paper's figure showed and what ours shows.
        draw: returns a matplotlib figure.
    """

    name: str
    paper: str
    section: str
    claim: str
    caption: str
    draw: Callable[[], "plt.Figure"] = field(repr=False, compare=False)
    module: str = ""


def figure(name: str, *, paper: str, section: str, caption: str, claim: str = "") -> Callable:
    """Register a drawing function as a report figure::

        @figure("bb83-bias-curves", paper="BB83", section="4", claim="BB83:E17",
                caption="Paper: ... Here: ...")
        def bias_curves():
            fig, ax = plt.subplots()
            ...
            return fig
    """

    def wrap(draw: Callable[[], "plt.Figure"]) -> Figure:
        return Figure(name, paper, section, claim, caption, draw, getattr(draw, "__module__", ""))

    return wrap


def render_png(fig: "plt.Figure", dpi: int = 110) -> bytes:
    """The PNG bytes of ``fig``, with no metadata that varies between runs."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, metadata={"Software": None}, pil_kwargs={"optimize": False})
    plt.close(fig)
    return buffer.getvalue()


def collect_figures(root: Path) -> list[Figure]:
    """Every figure registered by ``experiments/figures_*.py``, sorted by name.

    Raises:
        ValueError: if a module fails to import or two figures share a name.
    """
    found: dict[str, Figure] = {}
    originals: dict[str, int] = {}
    for path in sorted((Path(root) / "experiments").glob(FIGURE_GLOB)):
        name = "betaverify_figures." + path.stem
        spec = importlib.util.spec_from_file_location(name, path)
        if spec is None or spec.loader is None:
            raise ValueError(f"{path}: cannot be imported")
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        try:
            spec.loader.exec_module(module)
        except Exception as exc:
            raise ValueError(f"{path}: failed to import ({type(exc).__name__}: {exc})") from exc
        for value in list(vars(module).values()) + list(getattr(module, "FIGURES", ())):
            if isinstance(value, Figure):
                if value.name in found:
                    if originals[value.name] == id(value):
                        continue  # the same figure, listed again in FIGURES
                    raise ValueError(f"figure {value.name!r} is registered twice ({found[value.name].module}, {path})")
                originals[value.name] = id(value)
                found[value.name] = Figure(
                    value.name, value.paper, value.section, value.claim, value.caption, value.draw, str(path)
                )
    return [found[k] for k in sorted(found)]
