"""``python -m betaverify``: the same command line as the ``betaverify`` console script."""

import sys

from .cli import main

sys.exit(main())
