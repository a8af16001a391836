"""``python -m drake_prosthesis.cli``: the same as ``drake-prosthesis``."""

import sys

from drake_prosthesis.cli import main

sys.exit(main())
