"""``python -m sb3_hrl2e.sweep``: see :mod:`sb3_hrl2e.sweep`."""

from sb3_hrl2e.sweep import main

main()
