"""``python -m tools`` is ``duv``."""

import sys

from tools.cli import main

sys.exit(main())
