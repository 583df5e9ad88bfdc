# Weights & Biases, offline by default: no login, no network (sync later with `wandb sync`).
defaults:
  - _base
  - _self_
backend: wandb
mode: offline
project: aac_rl
