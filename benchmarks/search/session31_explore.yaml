# The explore methods as they were in session 31 (docs/results.md "A success screen", the runs
# with screen_robust_weight 0): qdgrasp run ... --config this-file repeats those runs. Since
# session 32 a slot's screened choices are ranked by p(success) + 0.3 p(robust).
explore:
  screen_robust_weight: 0    # the choices ranked by their success estimate alone
