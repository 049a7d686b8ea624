"""``python -m mjland`` runs the mjland command."""

import sys

from mjland.cli import main

sys.exit(main())
