"""``python -m baselines.optimal``: see :mod:`baselines.optimal.cli`."""

from baselines.optimal.cli import main

raise SystemExit(main())
