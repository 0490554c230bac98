"""``python -m tracer_cli`` runs the command-line interface."""

import sys

from tracer_cli import main

sys.exit(main())
