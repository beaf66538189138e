"""``python -m armkit.bench GROUP...``."""

import sys

from armkit.bench import main

sys.exit(main())
