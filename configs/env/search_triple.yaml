# Triple-peg hole search, a task with headroom for the Cartesian end effector (docs/envs.md,
# "Presets with headroom (Cartesian end effector)"). The fixture (all three holes, one body) lies
# up to +-4.25 mm off its nominal position in x and y (not observed), beyond the ~2.5 mm from
# which the chamfer guides a peg in, so the PD force controller alone often rests on the top face
# until time-out. The action adds to the controller's step (paper eq. 7, residual_additive): a
# policy can search sideways where the controller would not. Train it with a zero-initialised
# actor output and fixed observation scales (configs/experiment/search_pegs.yaml). Zero-residual
# baseline at setting f05_c1 (measured): 60% of the trainer's 5 x 20
# evaluation episodes of seeds 0-4 (40-85% per seed; 39% on the pilots' older evaluation
# episodes); 47% of 160 independent episodes. TD3 pilot (seed 0): near the baseline
# until ~2.7e4 frames, 90-100% from 4.9e4 to 5.8e4.
defaults:
  - _base
  - _self_
n_pegs: 3
action_mode: residual_additive
step_reward: -0.01
hole_noise_mm: 4.25
