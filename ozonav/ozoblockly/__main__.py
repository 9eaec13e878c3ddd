"""``python -m ozonav.ozoblockly`` writes the committed ``ozoblockly/*.ozocode`` files."""

from .eso import main

raise SystemExit(main())
