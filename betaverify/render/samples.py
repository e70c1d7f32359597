"""Small sample control polygons and graphs (for the CLI, tests and experiments).

The goblet is a surface of revolution in the spirit of BD85 Figure 9: a profile
polygon ``(r_i, z_i)`` swept around the z axis. The angular direction is closed
by repeating the first three angles (``m = k + 3`` columns for ``k`` angles), so
the spline surface closes up; the foot starts with a triple vertex on the axis,
so the first rows of patches have coincident control vertices (a deliberately
degenerate, pole-like region).
"""

from __future__ import annotations

import numpy as np

__all__ = ["GOBLET_PROFILE", "goblet", "sample_curves"]

#: (radius, height) of the goblet's profile polygon, foot to rim.
GOBLET_PROFILE = (
    (0.0, 0.0), (0.0, 0.0), (0.0, 0.0),
    (1.0, 0.0), (1.1, 0.12), (0.25, 0.3), (0.15, 1.0), (0.2, 1.6),
    (1.0, 1.9), (1.3, 2.8), (1.25, 3.3),
)


def goblet(sides: int = 8, profile=GOBLET_PROFILE) -> np.ndarray:
    """Control graph of a goblet-like surface of revolution.

    Args:
        sides: number of distinct angles ``k >= 3`` around the axis.
        profile: (radius, height) pairs, at least 4.

    Returns:
        (len(profile), sides + 3, 3) array ``V[i, j] = (r_i cos t_j, r_i sin t_j, z_i)``
        with ``t_j = 2 pi j / sides`` (columns ``sides .. sides + 2`` repeat ``0 .. 2``).
    """
    if sides < 3:
        raise ValueError(f"a goblet needs at least 3 sides, got {sides}")
    prof = np.asarray(profile, dtype=np.float64)
    if prof.ndim != 2 or prof.shape[1] != 2 or prof.shape[0] < 4:
        raise ValueError(f"profile must be at least 4 (radius, height) pairs, got shape {prof.shape}")
    theta = 2 * np.pi * (np.arange(sides + 3) % sides) / sides
    r, z = prof[:, 0:1], prof[:, 1:2]
    return np.stack([r * np.cos(theta), r * np.sin(theta), np.broadcast_to(z, (len(prof), sides + 3))], axis=-1)


def sample_curves() -> dict[str, tuple[np.ndarray, float]]:
    """Named sample curves ``name -> (control vertices, beta2)`` of unit-ish size."""
    k = np.arange(10)
    wave = np.stack([k / 3.0, np.where(k % 2 == 0, 0.0, 1.0)], axis=1)
    a = np.linspace(0, 4 * np.pi, 14)
    helix = np.stack([np.cos(a), np.sin(a), a / (2 * np.pi)], axis=1)
    corner = np.array([[0, 0], [1, 0], [2, 0], [3, 0], [3, 1], [3, 2], [3, 3], [2, 3], [1.5, 1.5], [1, 3], [0, 3]],
                      dtype=np.float64)
    return {
        "wave (beta2=0)": (wave, 0.0),
        "helix 3-D (beta2=2)": (helix, 2.0),
        "corners (beta2=20)": (corner, 20.0),
        "corners (beta2=0)": (corner, 0.0),
    }
