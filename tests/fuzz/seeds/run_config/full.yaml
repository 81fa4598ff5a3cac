qdgrasp_version: 0.1.0
hand: builtin:parallel
object: builtin:mug
object_mass: 0
object_scale: 1
object_density: 0
assets: ""
reference: ""
reference_frame: mesh
finder_box: seed
contact_normals: seed
contact_points: ""
record_evaluations: false
method: contact_me_scs
budget: 10
seed: 0
threads: 0
batch_size: 500
sigma: 0.10000000000000001
per_gene_probability: 0.29999999999999999
resample_invalid: true
seed_random_baseline: false
reuse_results: true
cell_size: 0.01
cma:
  emitters: 15
  batch: 36
  sigma0: 0.5
  learning_rate: 0.01
  threshold_min: -1
explore:
  sigmas:
    - 0.02
    - 0.10000000000000001
    - 0.29999999999999999
  iso_line: true
  p_min: 0.050000000000000003
  adaptation: 0.29999999999999999
  skip_known_cells: true
  settled_after: 1
  dead_after: 4
  tries: 32
  evaluation_cost: 5
  redraw_cost: 0.10000000000000001
  valid_cost: 0
  robust_retry: false
  retry_sigma: 0.02
  shares_of_valid: false
  screen: true
  screen_ratio: 0.95
  screen_neighbours: 10
  screen_prior: 0.3
  screen_angle: 0.5
  screen_choices: 2
  screen_robust_weight: 0.5
physics: default
protocol:
  time_step: 0.0041666666666666666
  solver_iterations: 50
  gravity: [0, 0, 0]
  lateral_friction: 0.5
  rolling_friction: 0.01
  spinning_friction: 0.10000000000000001
  closing_steps: 100
  closing_still_velocity: 0
  closing_still_steps: 3
  steps_per_target: 68
  world_shake_axes: false
  hold_max_velocity: 10
  finger_position_gain: 0.10000000000000001
  finger_velocity_gain: 1
  max_distance: 10
  overlap_margin: 0.001
  shakes:
    - {name: translation, mount_joint: 2, amplitude: 0.20000000000000001, position_gain: 2.8199999999999998, velocity_gain: 64, max_velocity: 10, force: 20}
    - {name: rotation, mount_joint: 3, amplitude: 0.78539816339744828, position_gain: 0.050000000000000003, velocity_gain: 1, max_velocity: 10, force: 100}
skip_free_closing: true
engine: bullet
mujoco:
  solver: newton
  cone: elliptic
  iterations: 2
  tolerance: 1e-08
  noslip_iterations: 0
  multiccd: false
  contacts: manifold
  condim: 6
  hull_margin: 0.001
  touch_distance: 0.00020000000000000001
  solref_timeconst: 0
  solref_dampratio: 1
  impratio: 100
  friction_scale: 1
  spinning_scale: 1
  rolling_scale: 1
  solimp: [0.98999999999999999, 0.98999999999999999]
  solimp_width: 0.001
domain_randomisation:
  trials: 0
  position_sd: 0.0050000000000000001
  orientation_sd: 0.52359877559829882
  rolling_friction: [0.01, 0.040000000000000001]
  spinning_friction: [0.10000000000000001, 0.40000000000000002]
