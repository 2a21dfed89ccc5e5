"""`python -m analysis.cli ...` runs the `shimmy` command line."""
import sys

from analysis.cli.entry import main

sys.exit(main())
