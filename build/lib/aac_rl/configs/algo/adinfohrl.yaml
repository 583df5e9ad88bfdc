# adInfoHRL (Osa, Tangkaratt, Sugiyama, ICLR 2019): option policies gated by the critic,
# options learnt by advantage-weighted information maximisation. algo.num_options: 2, 4, 6.
defaults:
  - _adinfohrl
  - _self_
