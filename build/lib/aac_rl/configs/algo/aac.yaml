# Actor-Average-Critic (the paper, eq. 11): TD3 whose target averages K frozen critic snapshots.
#   algo.num_snapshots       K (paper: 2, 3, 5, 10)
#   algo.snapshot_source     online (paper text, Averaged-DQN) | target (authors' code)
#   algo.snapshot_interval   updates between two snapshots
defaults:
  - _actor_critic
  - _self_
algo: aac
