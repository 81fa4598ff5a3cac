# The explore methods as they were in session 22 ("defaults" in docs/results.md's section "The
# defaults since session 22"): qdgrasp run ... --config this-file repeats those runs. Since
# session 23 robust_fallback is on by default, since session 24 resample_missing, since session
# 31 the success screen.
explore:
  robust_fallback: false     # a slot whose draws find only known cells takes its last draw
  resample_missing: false    # re-sampling asks whole batches and drops the extra valid grasps
  screen: false              # every candidate that passes the cell rules is simulated
