# Peg-in-hole with 1 peg(s) held by the ABB IRB 4600 arm (docs/envs.md, "The IRB 4600 arm").
# Every field of aac_rl.envs.PegInHoleConfig is a key here.
#
# As the Cartesian presets: the authors' residual on the PD force controller, which on the arm
# moves the equilibrium of the task-space impedance controller (paper eq. 9), and the code's
# -0.01 step reward. The zero residual inserts in 100% of the paper's settings
# (benchmarks/scripted_success.py --set robot=irb4600 --set action_mode=residual_force).
# The paper's joint-space action (eq. 8): env.action_mode=joint_pd.
defaults:
  - _base
  - _self_
robot: irb4600
n_pegs: 1
action_mode: residual_force
step_reward: -0.01
