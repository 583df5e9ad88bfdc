# TD3 (Fujimoto et al., 2018) through TorchRL's TD3Loss, with the paper's hyperparameters.
defaults:
  - _actor_critic
  - _self_
algo: td3
