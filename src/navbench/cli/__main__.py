"""``python -m navbench.cli``: the same as the ``navbench`` command."""

from navbench.cli import main

raise SystemExit(main())
