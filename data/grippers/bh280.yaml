# Barrett BH280 (protocol 7.3). Closed = URDF lower (2.44 / 0.84 rad), open = upper (0).
# The two spread joints are not driven: their start value comes from two genes.
name: bh280
urdf: grippers/bh280/barrett_hand_280.urdf
urdf_source: "Robotnik's barrett_hand_description package (barrett_hand_common)"
base_link: base_link
approach_axis: [0, 0, 1]
roll_axis: [0, 0, 1]
post_rotation:
  - {axis: [0, 0, 1], angle: -1.5707963267948966}
finger_links: [bh_finger_32_link, bh_finger_33_link, bh_finger_11_link, bh_finger_12_link,
               bh_finger_13_link, bh_finger_21_link, bh_finger_22_link, bh_finger_23_link]
actuated_joints:                 # force / velocity from the URDF when omitted
  - {name: bh_j12_joint, open: 0.0, closed: 2.44}
  - {name: bh_j13_joint, open: 0.0, closed: 0.84}
  - {name: bh_j22_joint, open: 0.0, closed: 2.44}
  - {name: bh_j23_joint, open: 0.0, closed: 0.84}
  - {name: bh_j32_joint, open: 0.0, closed: 2.44}
  - {name: bh_j33_joint, open: 0.0, closed: 0.84}
synergies:
  - {name: close, joints: [bh_j12_joint, bh_j13_joint, bh_j22_joint, bh_j23_joint, bh_j32_joint, bh_j33_joint]}
gene_joints:                     # q = proj(g, [3.1416, 0]) (protocol 5)
  - {name: bh_j11_joint, range: [3.1416, 0.0]}
  - {name: bh_j21_joint, range: [3.1416, 0.0]}
wrist_palm_offset: 0.075
standoff: [0.008, 0.103]
base_hold_force: 100
