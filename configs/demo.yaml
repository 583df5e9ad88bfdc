# aac-rl demo: the scripted search-and-insert baseline (aac_rl.envs.ScriptedInsertion).
#   aac-rl demo env=triple setting=f10_c1 episodes=50 video=triple.mp4
#   aac-rl demo env=arm_triple video=arm.mp4 camera=robot/cell   # the whole arm in view
defaults:
  - env: single
  - setting: f05_c1
  - _self_

episodes: 20
seed: 0
video: scripted_insertion.mp4   # null: no video
camera: front                   # front / close (the fixture); robot/cell with env.robot=irb4600
