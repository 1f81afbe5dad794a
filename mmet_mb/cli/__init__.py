"""The ``mmet-mb`` command line (console script ``mmet_mb.cli:main``; also ``python -m mmet_mb.cli``).

One module per job: ``parser`` (the argument parser and ``main``, which turns a user's mistake into one
line and exit status 2), ``options`` (what the subcommands share: parameters, --out, the release
options), ``run`` (the ``run`` subcommand), ``studies`` (``models``, ``figures``, ``plan``, ``modes``,
``sweep``), ``serve`` (the browser subcommands ``view`` and ``live``).
"""

from .parser import build_parser, main
from .run import EXIT_OVERSTRESSED

__all__ = ["EXIT_OVERSTRESSED", "build_parser", "main"]
