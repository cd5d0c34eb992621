import sys

from symbiont.interface.cli import main

sys.exit(main())
