"""``python -m armkit ...``: the same as the ``armkit`` command."""

import sys

from armkit.cli import main

sys.exit(main())
