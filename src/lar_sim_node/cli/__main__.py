"""``python -m lar_sim_node.cli`` = the ``lar`` command."""

import sys

try:
    from lar_sim_node.cli import main
except KeyboardInterrupt:  # Ctrl-C while the command is still being imported
    sys.stderr.write("lar: interrupted\n")
    sys.exit(130)

sys.exit(main())
