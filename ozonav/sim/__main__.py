"""``python -m ozonav.sim``: thesis Table 5.3 with virtual Ozobots (see :mod:`ozonav.cli.sim_table`)."""

from ..cli.sim_table import main

raise SystemExit(main())
