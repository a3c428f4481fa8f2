"""``python -m lucy`` is the ``lucy`` command."""

import sys

from lucy.cli import main

sys.exit(main())
