"""``python -m veloce_rt COMMAND ...``: the same as ``veloce-rt COMMAND ...``."""

import sys

from .cli import main

if __name__ == "__main__":  # imported (e.g. to check the package imports), it runs nothing
    sys.exit(main())
