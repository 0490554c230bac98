"""``python -m tracer`` runs the command-line interface."""

import sys

from tracer_cli.main import main

sys.exit(main())
