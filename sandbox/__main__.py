"""`python -m sandbox` lands in the same CLI as the `sandbox` script."""

import sys

from sandbox.cli import main

sys.exit(main())
