"""``python -m colift.cli``."""

from . import main

raise SystemExit(main())
