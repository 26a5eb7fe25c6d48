"""``python -m robustqual``: the same command line as ``robustqual``."""
import sys

from .cli.main import main

if __name__ == "__main__":
    sys.exit(main())
