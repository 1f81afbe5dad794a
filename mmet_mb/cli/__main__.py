"""``python -m mmet_mb.cli``: the same as the ``mmet-mb`` console script."""

import sys

from .parser import main

if __name__ == "__main__":       # guarded: importing this module (tests/test_imports.py) runs nothing
    sys.exit(main())
