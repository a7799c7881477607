# HRL2E hyperparameters in rl-baselines3-zoo's format, keyed by gymnasium env id ("default" for any
# other id). Every key is an HRL2E constructor argument or one the zoo consumes itself
# (n_timesteps, env_wrapper, env_kwargs, monitor_kwargs, ...); tests/test_zoo.py builds a model
# from each entry. Sources: HRL2E paper Sec. V-A (Qin, Wang, Chen, IJCNN 2022); HIRO's settings
# (Nachum et al. 2018, App. C); the HRL2E authors' code (github qin-you/HRL2E at 8bc8424,
# train_param_hiro.csv, hiro.py, ensemble.py) for the paper's tasks.

# HIRO's AntMaze (target (0, 16), 1500-step training episodes)
hrl2e/AntMaze-v0: &hiro_ant
  n_timesteps: !!float 1e6
  policy: MlpPolicy
  n_low_level_policies: 3
  c: 10
  learning_rate: !!float 1e-3
  actor_learning_rate: !!float 1e-4
  gate_learning_rate: !!float 1e-3
  buffer_size: 200000
  learning_starts: 5000
  batch_size: 100
  gate_batch_size: 100
  tau: 0.005
  gamma: 0.99
  high_level_reward_scale: 0.1
  gate_learning_starts: 10000
  policy_kwargs: "dict(net_arch=[300, 300])"
  # the wrapper gives float32 observations and the goal space (raw float64 observations of a VecEnv
  # fail in the gates' forward pass after gate_learning_starts)
  env_wrapper: sb3_hrl2e.common.wrappers.GoalConditionedAntWrapper
  monitor_kwargs: "dict(info_keywords=('is_success',))"

# The HRL2E paper's experiment (Fig. 3) with the authors' protocol: their AntMaze, train_param_hiro.csv
# row 3 and hiro.py/ensemble.py at 8bc8424 ("gate0.5", the last commit with K = 3 and gates).
# Evaluation: 20 episodes every 1e4 steps with the "hrl2e" protocol (sb3_hrl2e.zoo.train's default here).
hrl2e/AntMazeHRL2E-v0: &authors
  <<: *hiro_ant
  n_timesteps: !!float 1.1e6          # 1e5 random steps + the paper's 1e6
  buffer_size: 300000                 # ExperienceBufferLow(max_timestep / 10)
  learning_starts: 100000             # start_timestep: uniformly random actions
  warmup_goal_distribution: normal    # random goals N(0, 1) * 10, clipped to +-10
  high_level_exploration_noise: 0.3   # expl_noise_std_h 3 on the +-10 goal range
  low_level_exploration_noise: 0.03333333333333333  # expl_noise_std_l 1 on the +-30 actions
  policy_delay: 1                     # policy_freq 1 on both levels
  gate_input: position                # Gate(goal_dim + goal_dim): G_k(f(s), g)
  gate_learning_starts: 10000         # gate_pretrain_threshold, counted from start_timestep
  gate_epsilon: 0.5                   # en_pick_action(..., epsilon=0.5)
  gate_train_freq: 30                 # step_update_gate every 3c steps
  gate_learning_rate: !!float 1e-4    # gate optimizer lr = actor_lr
  low_level_done_threshold: 1.5       # done_judge_low(goal): ||g_t|| <= 1.5
  high_level_done_on_success: true    # done_h = success_judge(next_state)
  env_kwargs: {terminate_on_success: false}  # episodes of episode_len steps, never cut by success
  # the authors' maths where it departs from the paper's text (docs/algorithm.md), bug included:
  correction_variant: authors         # correction_before_train: sample 0's states, target actor of member 0
  critic_input_units: env             # CriticLow / CriticHigh see raw actions (+-30) and goals (+-10)
  target_noise_draw: per_batch        # one smoothing-noise vector per mini-batch
  gate_score_label: dcos              # gate_score_cal: displacement projected on the goal (commit ce1e716)
  # not set: ensemble_update (their en_update's member-by-member order is `sequential`; the preset
  # keeps Eq. 12's `simultaneous`, as the five-seed Fig. 3 grid was trained, docs/algorithm.md)

# HIRO's AntPush (target (0, 19), 1000-step episodes) with the authors' protocol (train_param_hiro.csv row 1)
hrl2e/AntPush-v0:
  <<: *authors

# HIRO's AntFall (target (0, 27, 4.5), 1000-step episodes, goals (x, y, z) with bound (10, 10, 0.5)),
# as the authors run it: train_param_hiro.csv row 2 is row 1 (AntPush) with goal_dim 3, so the
# authors' protocol above. Noise is relative to each goal dimension's bound: exploration std 3 in x
# and y, 0.15 in z (deviation: their expl_noise_std_h 3 is absolute in every dimension, which
# saturates z's +-0.5 range; likewise their target smoothing std 0.2, clip 0.5).
hrl2e/AntFall-v0:
  <<: *authors

# A diagnostic task (not a paper task): the target straight ahead along the open corridor; the
# authors' preset, 1e5 random steps + 1.5e5 learning steps, evaluated 10 x 500 steps every 1e4 steps
hrl2e/AntCorridor-v0:
  <<: *authors
  n_timesteps: 250000

# gymnasium-robotics mazes: Dict observations go through the goal-conditioned wrapper; their info
# has "success" (the wrapper adds "is_success" outside the zoo's Monitor, which the EvalCallback reads)
AntMaze_UMaze-v5: &robotics_maze
  <<: *hiro_ant
  monitor_kwargs: "dict(info_keywords=('success',))"

PointMaze_UMaze-v3:
  <<: *robotics_maze
  n_timesteps: !!float 3e5
  learning_starts: 1000
  gate_learning_starts: 2000
  policy_kwargs: "dict(net_arch=[64, 64])"
  # the point's actions are +-1 and subgoals +-1.25: the ant's relative noise (std 1 of +-30) is too small
  low_level_exploration_noise: 0.2
  low_level_target_policy_noise: 0.2
  low_level_target_noise_clip: 0.5
  high_level_exploration_noise: 0.2

default:
  <<: *robotics_maze
  monitor_kwargs: "dict()"
