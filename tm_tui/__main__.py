from tm_tui.cli import main

raise SystemExit(main())
