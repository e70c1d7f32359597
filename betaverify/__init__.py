"""betaverify: machine-checked Beta-splines (Barsky-Beatty 1983, Barsky-DeRose 1985)."""

__version__ = "0.1.0"
