import sys

from fdd_engine.cli import main

sys.exit(main())
