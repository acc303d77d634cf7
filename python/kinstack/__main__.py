"""``python -m kinstack``: the ``kinstack`` command line (kinstack.cli)."""

import sys

from kinstack.cli import main

sys.exit(main())
