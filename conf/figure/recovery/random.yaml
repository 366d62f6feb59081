# @package params.recovery
# The first recovery rule: a stalled robot heads for a random free point detour_distance away
# (30-step window); the recovery study (conf/figure/recovery.yaml) starts from it.
defaults:
  - sensed
  - _self_
mode: random
window: 30
