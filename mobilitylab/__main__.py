"""``python -m mobilitylab``: see :mod:`mobilitylab.cli`."""

import sys

from .cli import main

sys.exit(main())
