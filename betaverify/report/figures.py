"""Figures of the reports, produced by code in ``experiments/``.

A module ``experiments/figures_*.py`` registers figures with :func:`figure`;
``betaverify report`` collects them by path (as claims are collected),
renders each to ``reports/figures/<name>.png`` and shows it in the paper's
report next to the claim it illustrates, with its caption.

Rendering is deterministic on one machine: matplotlib's Agg backend, a fixed
size and dpi, no timestamps or software name in the PNG metadata, and any
randomness from a seeded generator, so regenerating gives identical bytes.

Across machines it is not: NumPy and XLA choose SIMD code by CPU, so plotted
values can differ in their last bits, and Agg turns that into antialiasing
levels on a few pixels (or a flipped depth order of two nearly coplanar facets).
:func:`rendering_difference` tells such noise from a changed figure, and
``betaverify report`` keeps the PNG it wrote before when it finds no difference,
so the reports do not change with the machine that regenerates them. Every
text of a figure (titles, labels, ticks, legends) is stored in the PNG's
``Description`` and compared exactly: a number printed in a figure must not
show rounding noise.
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
import numpy as np  # noqa: E402
from matplotlib.text import Text  # noqa: E402

__all__ = ["Figure", "collect_figures", "figure", "figure_texts", "render_png", "rendering_difference"]

FIGURE_GLOB = "figures_*.py"

# Rendering noise, in 8-bit levels and fractions of the image's pixels: any
# number of pixels may differ by up to NOISE_LEVELS (antialiasing, the shading
# of a facet), at most NOISY_PIXELS of them by any amount, and at most
# STRONG_PIXELS by more than NOISE_LEVELS (a pixel column at an edge that a
# last-bit change moved across). A curve moved by a tenth of a pixel, or a
# changed glyph, is more than that.
NOISE_LEVELS = 32
NOISY_PIXELS = 0.005
STRONG_PIXELS = 0.0001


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

    @property
    def file(self) -> str:
        """Its PNG's path relative to the reports folder: ``figures/<name>.png``."""
        return f"figures/{self.name}.png"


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


def figure_texts(fig: "plt.Figure") -> str:
    """Every visible, non-empty text of ``fig``, one per line, in drawing order."""
    fig.canvas.draw()  # tick labels exist only once the figure is laid out
    texts = [t.get_text() for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]
    return "\n".join(t.replace("\n", " ") for t in texts)


def render_png(fig: "plt.Figure", dpi: int = 110) -> bytes:
    """The PNG bytes of ``fig``, with no metadata that varies between runs and
    its texts (:func:`figure_texts`) as the ``Description``."""
    buffer = io.BytesIO()
    metadata = {"Software": None, "Description": figure_texts(fig)}
    fig.savefig(buffer, format="png", dpi=dpi, metadata=metadata, pil_kwargs={"optimize": False})
    plt.close(fig)
    return buffer.getvalue()


def _decoded(png: bytes) -> tuple[np.ndarray, str]:
    from PIL import Image

    with Image.open(io.BytesIO(png)) as image:
        return np.asarray(image.convert("RGBA"), dtype=np.int16), image.info.get("Description", "")


def rendering_difference(old: bytes, new: bytes) -> str:
    """How the figure in the PNG ``new`` differs from the one in ``old``, or ``""``
    if it does not beyond rendering noise: the same size, the same texts, and
    pixels within the noise bounds (``NOISE_LEVELS``, ``NOISY_PIXELS``,
    ``STRONG_PIXELS``). Identical bytes are no difference."""
    if old == new:
        return ""
    try:
        a, old_texts = _decoded(old)
    except (OSError, ValueError) as exc:  # PIL.UnidentifiedImageError is an OSError
        return f"the old file is not a readable PNG ({exc})"
    b, new_texts = _decoded(new)
    if a.shape != b.shape:
        return f"size {a.shape[1]}x{a.shape[0]} -> {b.shape[1]}x{b.shape[0]}"
    if old_texts != new_texts:
        before, after = old_texts.split("\n"), new_texts.split("\n")
        changed = next(((x, y) for x, y in zip(before, after) if x != y), None)
        if changed is None:
            return f"{len(before)} texts -> {len(after)}"
        return f"text {changed[0]!r} -> {changed[1]!r}"
    levels = np.abs(a - b).max(axis=-1)
    pixels = levels.size
    noisy, strong = int(np.count_nonzero(levels)), int(np.count_nonzero(levels > NOISE_LEVELS))
    if noisy > NOISY_PIXELS * pixels or strong > STRONG_PIXELS * pixels:
        return (f"{noisy} pixels differ ({strong} by more than {NOISE_LEVELS} levels); "
                f"noise is at most {int(NOISY_PIXELS * pixels)} ({int(STRONG_PIXELS * pixels)}) of {pixels}")
    return ""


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
