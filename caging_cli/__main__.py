"""``python -m caging_cli``: the ``caging`` console script without the installed script."""

import sys

from .main import main

sys.exit(main())
