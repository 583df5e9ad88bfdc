# DDPG (Lillicrap et al., 2016) through TorchRL's DDPGLoss: one critic, no target smoothing.
defaults:
  - _actor_critic
  - _self_
algo: ddpg
policy_delay: 1
