"""``python -m wolfvla.cli``: the same as the ``wolfvla`` console script."""

import sys

from wolfvla.cli import main

sys.exit(main())
