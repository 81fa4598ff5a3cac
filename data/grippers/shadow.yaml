# Shadow Dexterous Hand (protocol 7.5). The base is base_link7, 0.32 m above the forearm (the
# URDF's fixed `offset` joint), as in the seed. Closed = URDF lower; start values are the seed's
# DEFAULT_JOINT_STATES (0, and THJ4 = 0.8). The seed's quirks are kept on purpose so results
# compare (protocol 14.16): the "last" finger group closes THJ5 instead of LFJ5/LFJ4, and the
# fixed tip joints of its lists are dropped here (they were no-ops).
name: shadow
urdf: grippers/shadow/shadow_hand.urdf
urdf_source: "the Shadow Dexterous Hand model of the Shadow Robot Company (sr_common / sr_description)"
base_link: base_link7
approach_axis: [0, -1, 0]        # the palm faces -y
roll_axis: [0, 1, 0]
post_rotation:                   # F = Ry(-pi/2) Rz(pi/2)
  - {axis: [0, 1, 0], angle: -1.5707963267948966}
  - {axis: [0, 0, 1], angle: 1.5707963267948966}
finger_links: [ffknuckle, ffproximal, ffmiddle, ffdistal, fftip, mfknuckle, mfproximal, mfmiddle,
               mfdistal, mftip, rfknuckle, rfproximal, rfmiddle, rfdistal, rftip, lfmetacarpal,
               lfknuckle, lfproximal, lfmiddle, lfdistal, thbase, thproximal, thhub, thmiddle, thdistal]
actuated_joints:                 # force / velocity from the URDF (100 / 5, FFJ2 500, thumb 2)
  - {name: FFJ3, open: 0.0, closed: 1.5708}
  - {name: FFJ2, open: 0.0, closed: 1.5708}
  - {name: FFJ1, open: 0.0, closed: 1.5708}
  - {name: MFJ3, open: 0.0, closed: 1.5708}
  - {name: MFJ2, open: 0.0, closed: 1.5708}
  - {name: MFJ1, open: 0.0, closed: 1.5708}
  - {name: RFJ3, open: 0.0, closed: 1.5708}
  - {name: RFJ2, open: 0.0, closed: 1.5708}
  - {name: RFJ1, open: 0.0, closed: 1.5708}
  - {name: LFJ3, open: 0.0, closed: 1.5708}
  - {name: LFJ2, open: 0.0, closed: 1.5708}
  - {name: LFJ1, open: 0.0, closed: 1.5708}
  - {name: THJ5, open: 0.0, closed: 1.047}
  - {name: THJ4, open: 0.8, closed: 1.309}
  - {name: THJ3, open: 0.0, closed: 0.2618}
  - {name: THJ2, open: 0.0, closed: 0.5237}
  - {name: THJ1, open: 0.0, closed: 1.571}
synergies:
  - {name: thumb_index, joints: [THJ5, THJ3, THJ2, THJ1, FFJ3, FFJ2, FFJ1]}
  - {name: thumb_mid, joints: [THJ5, THJ3, THJ2, THJ1, MFJ3, MFJ2, MFJ1]}
  - {name: thumb_index_mid, joints: [THJ5, THJ3, THJ2, THJ1, FFJ3, FFJ2, FFJ1, MFJ3, MFJ2, MFJ1]}
  - {name: all, joints: [THJ5, THJ4, THJ3, THJ2, THJ1, FFJ3, FFJ2, FFJ1, MFJ3, MFJ2, MFJ1, RFJ3, RFJ2, RFJ1, LFJ3, LFJ2, LFJ1]}
wrist_palm_offset: 0.0
standoff: [0.01, 0.155]
base_hold_force: 1000
