# adInfoHRL as its official code (TakaOsa/adInfoHRL) ran: AdInfoHRLConfig.authors_code()
# (docs/hrl.md, "Running it as the official code ran"). algo.num_options: 2, 4, 6.
defaults:
  - _adinfohrl
  - _self_
objective: authors_code
importance_weights: inverse_density
policy_batch_size: 400
learning_starts: 1000
init_random_frames: 10000
actor_last_layer_init: 0.003
critic_last_layer_init: 0.003
option_last_layer_init: 0.003
