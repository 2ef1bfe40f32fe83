"""`python -m freecad.airbagfold.cli`, the command line's module before it moved to batch/."""
import sys

from .batch.cli import main

if __name__ == "__main__":
    sys.exit(main())
