"""``python -m cpfleet`` runs the command line."""

import sys

from cpfleet.cli import main

sys.exit(main())
