"""`python -m pushlearn_cli ...` is the `ros2` command (see scripts/setup.sh)."""

import sys

from pushlearn_cli.main import main

sys.exit(main())
