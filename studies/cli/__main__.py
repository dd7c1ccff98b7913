"""``python -m spraybench.studies.cli`` runs the ``spraybench`` command line."""

import sys

from spraybench.studies.cli import main

sys.exit(main())
