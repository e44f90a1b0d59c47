"""``python -m deltagas`` is the ``deltagas`` command."""

import sys

from .cli import main

sys.exit(main())
