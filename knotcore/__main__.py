from knotcore.cli import main

raise SystemExit(main())
