"""``python -m cgplus``: the ``cgplus`` command."""

import sys

from .cli import main

sys.exit(main())
