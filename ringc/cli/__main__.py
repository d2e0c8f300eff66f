"""`python -m ringc.cli`, and `python ringc/cli` from a checkout: the `ringc` command."""
if not __package__:      # `python ringc/cli`: run as the package's module instead
    import os
    import runpy
    import sys

    # The script's folder (ringc/cli) would shadow top-level modules (errors, progress, ...) with ringc's
    # own: the folder holding the ringc package goes first instead, so this checkout's ringc runs.
    sys.path[0] = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    runpy.run_module("ringc.cli", run_name="__main__", alter_sys=True)
    raise SystemExit(0)

import sys

from . import main

sys.exit(main())
