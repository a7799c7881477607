"""``python -m sb3_hrl2e.zoo.sweep``: see :mod:`sb3_hrl2e.zoo.sweep`."""

from sb3_hrl2e.zoo.sweep import main

main()
