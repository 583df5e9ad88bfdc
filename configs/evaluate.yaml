# aac-rl evaluate: test a trained policy on any env configuration (the paper's "tested").
#   aac-rl evaluate checkpoint=runs/RUN env=dual env.friction=1.0 episodes=20 video=true
# Without env overrides the env of the checkpoint's run is used.
defaults:
  - env: single
  - setting: f05_c1
  - _self_

checkpoint: ???
episodes: 20
seed: 12345
video: false
per_episode: false         # also write each episode's outcome, end pose, action saturation, option use
output: null               # where to write the metrics JSON (default: next to the checkpoint)
