"""``python -m ozonav.camera caps --robots 6 --out caps.pdf``: camera tools (see :mod:`ozonav.cli.camera`)."""

from ..cli.camera import main

raise SystemExit(main())
