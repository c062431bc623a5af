"""`python -m embody` runs the command line."""

import sys

from embody.cli import main

sys.exit(main())
