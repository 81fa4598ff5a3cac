# The explore methods as they were up to session 30 ("defaults" in docs/results.md's section "A
# success screen"): qdgrasp run ... --config this-file repeats those runs. Since session 31 the
# success screen is on by default, with screen_ratio 0.95 and screen_choices 2
# (docs/qd-core.md "A success screen").
explore:
  screen: false              # every candidate that passes the cell rules is simulated
