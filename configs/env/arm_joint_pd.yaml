# One peg on the IRB 4600 arm in the paper's joint-space action (eq. 8): the action is the change
# of the desired joint angles and the desired joint velocities (12,), torque
# Kp (q_d - q) + Kd (qdot_d - qdot) from MuJoCo's position + velocity actuators. The observation
# adds joint_pos and joint_vel (the actor reads `observation`; a critic can take them through
# algo.critic_inputs=[joint_pos,joint_vel]).
# Measured (docs/envs.md, "joint_pd on the arm"): the zero action (the untrained
# zero-initialised actor) succeeds in 0% of episodes; TD3 pilots (one seed, 10 evaluation
# episodes) reached 100% / 90% / 0% / 100% at 5e3 / 1e4 / 1.5e4 / 2e4 frames with one peg,
# 40% at 1e4 frames with env.n_pegs=2, and 10% / 0% at 5e3 / 1e4 frames with 3 pegs. (TD3's
# uniform-random warm-up touches the fixture; the unsafe reward -1 + D_t/D_e presumably pays
# it for depth.)
defaults:
  - _base
  - _self_
robot: irb4600
n_pegs: 1
action_mode: joint_pd
step_reward: -0.01
