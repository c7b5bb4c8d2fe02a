"""``python -m radiometry ...``: the same command line as ``radiometry ...``."""

import sys

from radiometry.cli import main

sys.exit(main())
