"""``python -m smca.cli``: the same as the ``smca`` command."""

import sys

from smca.cli import main

sys.exit(main())
