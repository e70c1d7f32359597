"""``python -m betaverify``: the same command line as the ``betaverify`` console script."""

from .launch import entry

entry()
