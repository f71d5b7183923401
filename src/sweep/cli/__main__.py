"""``python -m sweep.cli``: the ``railsweep`` command."""

import sys

from sweep.cli import main

sys.exit(main())
