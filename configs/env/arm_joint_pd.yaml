# One peg on the IRB 4600 arm in the paper's joint-space action (eq. 8): the action is the change
# of the desired joint angles and the desired joint velocities (12,), torque
# Kp (q_d - q) + Kd (qdot_d - qdot) from MuJoCo's position + velocity actuators. The observation
# adds joint_pos and joint_vel (the actor reads `observation`; a critic can take them through
# algo.critic_inputs=[joint_pos,joint_vel]).
# Measured (docs/envs.md, "joint_pd on the arm"): the zero action (the untrained
# zero-initialised actor) succeeds in 0% of episodes; a TD3 pilot (one seed) reached 10/10 at
# 5000 frames (TD3's uniform-random warm-up touches the fixture, and the unsafe reward
# -1 + D_t/D_e presumably pays it for depth).
defaults:
  - _base
  - _self_
robot: irb4600
n_pegs: 1
action_mode: joint_pd
step_reward: -0.01
