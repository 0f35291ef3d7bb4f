"""``python -m lfd_sim.cli``: the ``lfd-sim`` command."""

import sys

from lfd_sim.cli import main

sys.exit(main())
