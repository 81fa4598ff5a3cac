# Wonik Allegro right hand (protocol 7.4). Closed = URDF lower; the start ("open") value is the
# seed's DEFAULT_JOINT_STATES: 0 for the flexion joints, 1.396 for the thumb opposition joint_12.
# joint_00 (index spread) is never commanded and stays at 0.
name: allegro
urdf: grippers/allegro/allegro_hand.urdf
urdf_source: "the allegro_hand_description package (Wonik / SimLab Allegro hand model)"
base_link: palm_link
approach_axis: [1, 0, 0]         # the palm faces -x; the axis pointing at the object is +x
roll_axis: [1, 0, 0]
post_rotation:                   # F = Ry(pi/2) Ry(pi)
  - {axis: [0, 1, 0], angle: 1.5707963267948966}
  - {axis: [0, 1, 0], angle: 3.141592653589793}
finger_links: [link_00, link_01, link_02, link_03, link_03_tip, link_04, link_05, link_06, link_07,
               link_07_tip, link_08, link_09, link_10, link_11, link_11_tip, link_12, link_13,
               link_14, link_15, link_15_tip]
actuated_joints:
  - {name: joint_14, open: 0.0, closed: 1.644}    # thumb
  - {name: joint_15, open: 0.0, closed: 1.719}
  - {name: joint_01, open: 0.0, closed: 1.61}     # index
  - {name: joint_02, open: 0.0, closed: 1.709}
  - {name: joint_03, open: 0.0, closed: 1.618}
  - {name: joint_05, open: 0.0, closed: 1.61}     # middle
  - {name: joint_06, open: 0.0, closed: 1.709}
  - {name: joint_07, open: 0.0, closed: 1.618}
  - {name: joint_09, open: 0.0, closed: 1.61}     # ring ("last")
  - {name: joint_10, open: 0.0, closed: 1.709}
  - {name: joint_11, open: 0.0, closed: 1.618}
initial_joints: {joint_12: 1.396}
synergies:                       # synergy gene s = rint(proj(g, [0, 3])) (protocol 5)
  - {name: thumb_index, joints: [joint_14, joint_15, joint_01, joint_02, joint_03]}
  - {name: thumb_mid, joints: [joint_14, joint_15, joint_05, joint_06, joint_07]}
  - {name: thumb_index_mid, joints: [joint_14, joint_15, joint_01, joint_02, joint_03, joint_05, joint_06, joint_07]}
  - {name: all, joints: [joint_14, joint_15, joint_01, joint_02, joint_03, joint_05, joint_06, joint_07, joint_09, joint_10, joint_11]}
wrist_palm_offset: 0.0
standoff: [0.012, 0.177133]
base_hold_force: 100
