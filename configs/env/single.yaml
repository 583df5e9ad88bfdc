# Peg-in-hole with 1 peg(s). Every field of aac_rl.envs.PegInHoleConfig is a key here; the
# per-episode ranges of domain randomisation are under env.randomization (null = fixed).
defaults:
  - _base
  - _self_
n_pegs: 1
