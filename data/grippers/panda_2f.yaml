# Franka Emika Panda hand (protocol 7.1). The URDF comes from the assets folder:
#   load_gripper_preset("panda_2f", {.assets_dir = "../shared/assets"})
name: panda_2f
urdf: grippers/panda_2f/panda_gripper.urdf
urdf_source: "Franka Emika's franka_description package (franka_ros)"
base_link: panda_hand            # the seed's six virtual joints above it are not the hand
approach_axis: [0, 0, 1]         # fingers extend along +z of the hand frame
roll_axis: [0, 0, 1]
post_rotation:                   # F = Rz(-pi/2) of protocol 6.3
  - {axis: [0, 0, 1], angle: -1.5707963267948966}
finger_links: [panda_leftfinger, panda_rightfinger]
actuated_joints:                 # open = URDF upper, closed = URDF lower (0 m)
  - {name: panda_finger_joint1, open: 0.04, closed: 0.0, force: 100, velocity: 100}
  - {name: panda_finger_joint2, open: 0.04, closed: 0.0, force: 100, velocity: 100}
synergies:
  - {name: close, joints: [panda_finger_joint1, panda_finger_joint2]}
wrist_palm_offset: 0.066         # s = wrist_palm_offset + d (protocol 6.2)
standoff: [0.0, 0.046]
max_opening: 0.08                # antipodal width limit
tool_center_point: [0, 0, 0.112] # the seed's wrist-to-closing-axis distance
base_hold_force: 100
