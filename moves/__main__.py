from moves.cli import main

raise SystemExit(main())
