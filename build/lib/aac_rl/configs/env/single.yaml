# Peg-in-hole with 1 peg(s). Every field of aac_rl.envs.PegInHoleConfig is a key here; the
# per-episode ranges of domain randomisation are under env.randomization (null = fixed).
#
# Training presets follow the authors' code, not eq. (5)'s constants (docs/envs.md, Reward):
# - residual_force: the action is a residual on a PD force controller (paper Sec. 3.2);
# - step_reward -0.01: with the paper's -0.1 per step an unsafe stop after ~10 steps
#   (about -1.9) pays better than a 31-step success (about -2.2), and agents learn to crash.
defaults:
  - _base
  - _self_
n_pegs: 1
action_mode: residual_force
step_reward: -0.01
