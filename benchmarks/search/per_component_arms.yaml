# The explore settings measured in docs/results.md "Sharing a batch by what each prior pays"
# (session 21, "fb30"): qdgrasp run ... --method mixture_explore --config this-file.
# Not the defaults yet: measured on the Panda (banana, tennis ball, bowl), not on the Allegro.
explore:
  arms_per_component: true  # each variation arm once per mixture component
  p_min: 0.02               # 15 arms: a floor of 0.3 of the batch in all
  sharpness: 2              # shares follow quality^2
  learn_first_batch: true   # generation 1 shared by what generation 0 bought
  first_batch: 30           # generation 0: 30 prior samples, 10 per component
