from rowpilot.app.cli import main

raise SystemExit(main())
