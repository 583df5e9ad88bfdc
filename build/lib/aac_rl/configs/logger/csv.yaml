# Metrics always go to RUN_DIR/metrics.jsonl; this picks the extra logger.
defaults:
  - _base
  - _self_
backend: csv
