"""``python -m hunting_ros.cli``: the ``hunting`` command."""

import sys

from . import main

sys.exit(main())
