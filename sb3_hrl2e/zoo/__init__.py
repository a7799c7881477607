"""The experiment layer, in the shape of rl-baselines3-zoo: what drives the algorithms of
``sb3_hrl2e.hrl2e``, ``sb3_hrl2e.hiro`` and ``sb3_hrl2e.hac`` through runs, sweeps and figures.
The algorithms and ``sb3_hrl2e.common`` never import it (``tests/test_import_graph.py``): a user of
the Python API needs none of it.

- :mod:`~sb3_hrl2e.zoo.register`: the algorithms' registry, where the zoo's YAML configs live, key
  and value checks, and their registration into ``rl_zoo3``;
- :mod:`~sb3_hrl2e.zoo.cli`: the ``sb3-hrl2e`` command; :mod:`~sb3_hrl2e.zoo.train` and
  :mod:`~sb3_hrl2e.zoo.enjoy`: the zoo's ``train`` and ``enjoy`` with our algorithms;
- :mod:`~sb3_hrl2e.zoo.sweep`: a grid of zoo runs on Ray Tune; :mod:`~sb3_hrl2e.zoo.hyperparams_opt`:
  the Optuna samplers of the zoo's ``-optimize``;
- :mod:`~sb3_hrl2e.zoo.runs`: what run folders recorded; :mod:`~sb3_hrl2e.zoo.metrics`: statistics
  over seeds; :mod:`~sb3_hrl2e.zoo.plots` and :mod:`~sb3_hrl2e.zoo.compare`: figures and tables of them;
- :mod:`~sb3_hrl2e.zoo.video` and :mod:`~sb3_hrl2e.zoo.trajectories`: an agent's episodes, watched
  and drawn.
"""
