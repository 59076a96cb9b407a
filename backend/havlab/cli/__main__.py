import sys

from havlab.cli import main

sys.exit(main())
