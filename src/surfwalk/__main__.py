"""python -m surfwalk → surfwalk.cli.main()."""

from surfwalk.cli import main

raise SystemExit(main())
