# HAC hyperparameters in rl-baselines3-zoo's format, keyed by gymnasium env id ("default" for any
# other id), mirroring hrl2e.yml's entries. Every key is a HAC constructor argument or one the zoo
# consumes itself; tests/test_zoo.py builds a model from each entry. Shared settings are HRL2E's
# (HRL2E paper Sec. V: "we keep the shared parameter settings consistent"); HAC's own: subgoal
# testing lambda = 0.3 (Levy et al., ICLR 2019) and, on the HIRO ant tasks, the deviations listed at
# hrl2e/AntMaze-v0 below.

# HIRO's AntMaze (target (0, 16), 1500-step training episodes).
# What HAC needs to walk on our ants (docs/algorithm.md, "HAC's preset: what it keeps from Levy's
# code"; evidence: docs/results/corridor/, HAC section). With the shared settings (H = 10 actions of
# 0.1 s, subgoal threshold 1.5, relabelled end goals reached within the success radius 5) HAC never
# leaves the start: every hindsight goal is already reached, so neither level learns.
hrl2e/AntMaze-v0: &hiro_ant
  c: 27                                 # Levy's H (time_scale): 2.7-s attempts
  goal_threshold: 0.1                   # below one attempt's reach (0.2-0.6), so hindsight goals teach (ours)
  end_goal_threshold: 0.4               # Levy's end-goal threshold, for the top level's relabelled goals
  subgoal_reach: 1.0                    # subgoals within 1 of the ant in each axis (ours; HIRO's relative goals)
  q_output: linear                      # no sigmoid: the top level keeps its gradient at the bound (ours)
  high_level_exploration_noise: 0.2     # Levy's noise, 0.2 of each half-range, on both levels
  low_level_exploration_noise: 0.2
  random_action_rate: 0.3               # Levy's random_action_perc
  high_level_gradient_steps: 10         # top-level updates every c steps (Levy's code: ~15x one per c)
  n_timesteps: !!float 1e6
  policy: MlpPolicy
  subgoal_test_rate: 0.3
  n_hindsight_goals: 3
  learning_rate: !!float 1e-3
  actor_learning_rate: !!float 1e-4
  buffer_size: 200000
  learning_starts: 5000
  batch_size: 100
  tau: 0.005
  gamma: 0.99
  policy_kwargs: "dict(net_arch=[300, 300])"
  env_wrapper: sb3_hrl2e.common.wrappers.GoalConditionedAntWrapper
  monitor_kwargs: "dict(info_keywords=('is_success',))"

# The HRL2E paper's experiment on the authors' AntMaze: hrl2e.yml's shared settings. The top level's
# Q bound (high_level_q_bound) is left to its default, derived from the horizon: ceil(1500 / c) = 56
# top-level actions give -(1 - 0.99^56) / 0.01 = -43.0. The shared exploration noise (0.3 on
# subgoals, 1/30 on torques) gives way to Levy's 0.2 on both (above).
hrl2e/AntMazeHRL2E-v0: &authors
  <<: *hiro_ant
  n_timesteps: !!float 1.1e6
  buffer_size: 300000
  learning_starts: 100000
  policy_delay: 1
  env_kwargs: {terminate_on_success: false}

# HIRO's AntPush with the same shared settings
hrl2e/AntPush-v0:
  <<: *authors

# HIRO's AntFall (target (0, 27, 4.5), 1000-step episodes, goal space (x, y, z)) with the same shared
# settings. Subgoals are absolute (x, y, z) in [-4, 12] x [-4, 28] x [-0.5, 5] (default_subgoal_range),
# reached within 1.5 in 3-D; the subgoal noise is relative to each dimension's half-range.
hrl2e/AntFall-v0:
  <<: *authors

# A diagnostic task (not a paper task): the target straight ahead along the open corridor, 500-step
# episodes; the same shared settings as the authors' tasks, 1e5 random steps + 1.5e5 learning steps
hrl2e/AntCorridor-v0:
  <<: *authors
  n_timesteps: 250000

# gymnasium-robotics mazes: the end goal is the episode's desired goal; success within 0.45. Back to the
# constructor's defaults: the walking settings above were measured on HIRO's ant only.
AntMaze_UMaze-v5: &robotics_maze
  <<: *hiro_ant
  c: 10
  goal_threshold: 0.5
  end_goal_threshold: null
  subgoal_reach: null
  q_output: sigmoid
  high_level_exploration_noise: 0.1
  low_level_exploration_noise: 0.03333333333333333
  random_action_rate: 0.0
  high_level_gradient_steps: 1
  monitor_kwargs: "dict(info_keywords=('success',))"

PointMaze_UMaze-v3:
  <<: *robotics_maze
  n_timesteps: !!float 3e5
  learning_starts: 1000
  goal_threshold: 0.3
  policy_kwargs: "dict(net_arch=[64, 64])"
  # the point's actions are +-1 and subgoals +-1.25: the ant's relative noise (std 1 of +-30) is too small
  low_level_exploration_noise: 0.2
  low_level_target_policy_noise: 0.2
  low_level_target_noise_clip: 0.5
  high_level_exploration_noise: 0.2

default:
  <<: *robotics_maze
  monitor_kwargs: "dict()"
