# qdgrasp's built-in parallel-jaw gripper ("builtin:parallel"): the URDF beside this file, so it
# works on a fresh machine without assets. Same conventions as panda_2f.
name: builtin_parallel
urdf: builtin_parallel.urdf
base_link: palm
approach_axis: [0, 0, 1]
roll_axis: [0, 0, 1]
post_rotation:
  - {axis: [0, 0, 1], angle: -1.5707963267948966}
finger_links: [left_finger, right_finger]
actuated_joints:
  - {name: left_finger_joint, open: 0.04, closed: 0.0, force: 100, velocity: 100}
  - {name: right_finger_joint, open: 0.04, closed: 0.0, force: 100, velocity: 100}
synergies:
  - {name: close, joints: [left_finger_joint, right_finger_joint]}
wrist_palm_offset: 0.058         # the palm face
standoff: [0.0, 0.046]
max_opening: 0.08
tool_center_point: [0, 0, 0.1054]
base_hold_force: 100
