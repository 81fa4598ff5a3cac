# Robotiq 2F-85 (protocol 7.2; not in the paper). The URDF writes the closed knuckle angle in
# `lower` (0.725 / -0.725) and the open one in `upper` (-0.10 / 0.10).
name: robotiq_2f
urdf: grippers/robotiq_2f/robotiq_85_gripper.urdf
urdf_source: "the community robotiq_arg85_description package (Robotiq 2F-85 model, ros-industrial robotiq)"
base_link: robotiq_85_base_link
approach_axis: [0, 0, 1]
roll_axis: [0, 0, 1]
finger_links: [left_inner_knuckle, left_inner_finger, right_inner_knuckle, right_inner_finger]
actuated_joints:                 # the fixed *_inner_finger_joints of the seed's list are no-ops
  - {name: left_inner_knuckle_joint, open: -0.10, closed: 0.725, force: 100, velocity: 100}
  - {name: right_inner_knuckle_joint, open: 0.10, closed: -0.725, force: 100, velocity: 100}
synergies:
  - {name: close, joints: [left_inner_knuckle_joint, right_inner_knuckle_joint]}
wrist_palm_offset: 0.088
standoff: [0.0, 0.0613]          # (149.3 - 88) mm
max_opening: 0.085
base_hold_force: 100
