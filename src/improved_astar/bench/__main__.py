"""``python -m improved_astar.bench``: the ``bench`` command on its own."""

import sys

from .cli import main

sys.exit(main())
