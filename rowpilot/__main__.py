from rowpilot.cli import main

raise SystemExit(main())
