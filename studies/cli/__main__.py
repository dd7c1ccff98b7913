"""``python -m studies.cli`` runs the ``spraybench`` command line."""

import sys

from studies.cli import main

sys.exit(main())
