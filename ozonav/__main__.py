"""``python -m ozonav`` is the ``ozonav`` command."""

from .cli import main

raise SystemExit(main())
