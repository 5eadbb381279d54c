"""``python -m cgplus.cli``: the ``cgplus`` command."""

import sys

from . import main

sys.exit(main())
