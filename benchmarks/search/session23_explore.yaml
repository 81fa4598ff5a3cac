# The explore methods as they were in session 23 (docs/results.md "The targets by script"):
# qdgrasp run ... --config this-file repeats those runs. Since session 24 resample_missing is on
# by default (docs/qd-core.md "Re-sampling only what is missing"), and since session 31
# the success screen.
explore:
  resample_missing: false    # re-sampling asks whole batches and drops the extra valid grasps
  screen: false              # every candidate that passes the cell rules is simulated
