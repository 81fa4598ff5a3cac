# A second hand for the dataset tests, on a fresh machine: qdgrasp's built-in parallel-jaw URDF
# with a fifth of the built-in's finger force (a description file, as a user brings a hand).
name: gentle_parallel
urdf: ../../data/grippers/builtin_parallel/builtin_parallel.urdf
base_link: palm
approach_axis: [0, 0, 1]
roll_axis: [0, 0, 1]
post_rotation:
  - {axis: [0, 0, 1], angle: -1.5707963267948966}
finger_links: [left_finger, right_finger]
actuated_joints:
  - {name: left_finger_joint, open: 0.04, closed: 0.0, force: 20, velocity: 100}
  - {name: right_finger_joint, open: 0.04, closed: 0.0, force: 20, velocity: 100}
synergies:
  - {name: close, joints: [left_finger_joint, right_finger_joint]}
wrist_palm_offset: 0.058
standoff: [0.0, 0.046]
max_opening: 0.08
tool_center_point: [0, 0, 0.1054]
base_hold_force: 20
