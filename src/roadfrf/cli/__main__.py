"""``python -m roadfrf.cli``: the ``roadfrf`` command."""

import sys

from .main import main

sys.exit(main())
