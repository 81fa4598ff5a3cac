# The explore methods' bandit as it was up to session 21 ("defaults" in docs/results.md's
# tables before "Sharing a batch by what each prior pays"): qdgrasp run ... --config this-file
# repeats those runs. Since session 22 the defaults are the "fb30" settings measured there
# (arms per component, p_min 0.02, sharpness 2, learn_first_batch, first batch of 30), and since
# session 23 robust_fallback is on, since session 24 resample_missing, since session 31 the
# success screen.
explore:
  arms_per_component: false  # one arm per variation, parents from every component
  p_min: 0.05                # every arm keeps at least 5% of a batch
  sharpness: 1               # probability matching: shares follow quality
  learn_first_batch: false   # generation 1 shared evenly
  first_batch: 0             # generation 0: a whole batch of prior samples
  robust_fallback: false     # a slot whose draws find only known cells takes its last draw
  resample_missing: false    # re-sampling asks whole batches and drops the extra valid grasps
  screen: false              # every candidate that passes the cell rules is simulated
