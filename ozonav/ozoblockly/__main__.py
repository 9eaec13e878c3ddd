"""``python -m ozonav.ozoblockly`` writes the committed ``ozoblockly/*.ozocode`` files."""

from ..cli.ozoblockly import main

raise SystemExit(main())
