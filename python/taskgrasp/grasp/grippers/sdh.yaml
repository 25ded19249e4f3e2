# Schunk SDH grasp types as data (thesis 4.7.2, table 4.1, figure 4.10).
#
# Frame g of every type: origin at the grasp centre, which is the gripper frame G of the robot
# (0.15 m in front of the palm, DESIGN.md), +z the approach (out of the palm), +y the closing
# axis of the lateral grasp. Lengths in m.
#
# Every finger is a contact vector: it starts open at `start` and closes along `direction` over
# `length` = d_f = 3.75 cm (positive voxels), with `spacing` = d_s = 1.5 cm behind the start that
# must stay free (penalty voxels). Starting 5.5 cm from the axis, the fingers reach objects
# 3.5 - 11.0 cm wide. The palm contact (lateral, tripodal) makes the palm face an observed
# surface between 1.75 and 5.5 cm in front of the grasp centre. The wrist constraint is the
# 12 cm wide hand, kept free over the last 10 cm of the straight-line approach, from 7 cm behind
# the grasp centre (where the fingers' spacing ends) back to 17 cm (past the palm at 15 cm).
# Directions are normalised when the file is loaded.
name: sdh
types:
  lateral:          # two opposed fingertips (finger and thumb) pinch, plus the palm contact
    fingers:
      - {start: [0.0, -0.055, 0.0], direction: [0, 1, 0], length: 0.0375, spacing: 0.015}
      - {start: [0.0, 0.055, 0.0], direction: [0, -1, 0], length: 0.0375, spacing: 0.015}
    palm: {start: [0.0, 0.0, -0.055], direction: [0, 0, 1], length: 0.0375, spacing: 0.015}
    constraints:
      - {min: [-0.06, -0.06, -0.17], max: [0.06, 0.06, -0.07]}
    approach_distance: 0.10
  tripodal:         # three fingertips 2 pi / 3 apart close on the axis, plus the palm contact
    fingers:
      - {start: [0.0, 0.055, 0.0], direction: [0, -1, 0], length: 0.0375, spacing: 0.015}
      - {start: [-0.0476314, -0.0275, 0.0], direction: [0.8660254, 0.5, 0], length: 0.0375, spacing: 0.015}
      - {start: [0.0476314, -0.0275, 0.0], direction: [-0.8660254, 0.5, 0], length: 0.0375, spacing: 0.015}
    palm: {start: [0.0, 0.0, -0.055], direction: [0, 0, 1], length: 0.0375, spacing: 0.015}
    constraints:
      - {min: [-0.06, -0.06, -0.17], max: [0.06, 0.06, -0.07]}
    approach_distance: 0.10
  power:            # proximal and distal pads of both sides close as a diamond at +-pi/6; no palm contact
    fingers:
      - {start: [0.0, -0.0476314, -0.0275], direction: [0, 0.8660254, 0.5], length: 0.0375, spacing: 0.015}
      - {start: [0.0, -0.0476314, 0.0275], direction: [0, 0.8660254, -0.5], length: 0.0375, spacing: 0.015}
      - {start: [0.0, 0.0476314, -0.0275], direction: [0, -0.8660254, 0.5], length: 0.0375, spacing: 0.015}
      - {start: [0.0, 0.0476314, 0.0275], direction: [0, -0.8660254, -0.5], length: 0.0375, spacing: 0.015}
    constraints:
      - {min: [-0.06, -0.06, -0.17], max: [0.06, 0.06, -0.07]}
    approach_distance: 0.10
  fingertip:        # the lateral's model at the fingertips: the thesis's fix for top-down grasps whose fingers
                    # hit the table (4.8.2), the robot's grasp frame G 4 cm behind the contacts
    fingers:
      - {start: [0.0, -0.055, 0.0], direction: [0, 1, 0], length: 0.0375, spacing: 0.015}
      - {start: [0.0, 0.055, 0.0], direction: [0, -1, 0], length: 0.0375, spacing: 0.015}
    palm: {start: [0.0, 0.0, -0.055], direction: [0, 0, 1], length: 0.0375, spacing: 0.015}
    constraints:
      - {min: [-0.06, -0.06, -0.17], max: [0.06, 0.06, -0.07]}
    approach_distance: 0.10
    frame_offset: {xyz: [0.0, 0.0, -0.04], rpy_deg: [0, 0, 0]}
  two_finger:       # the two rotating fingers turned to face each other (90 deg) pinch with their pads, the thumb
                    # stays open: a closing axis (G's x) across the hand, so that on a tilted approach both
                    # tips stand at one height (flat objects: docs/grasp.md "Two-finger pinch"); the closing
                    # plane lies 1.9 cm off the hand axis, where the fingers' knuckles are; no palm contact
    fingers:
      - {start: [-0.055, 0.019, 0.0], direction: [1, 0, 0], length: 0.0375, spacing: 0.015}
      - {start: [0.055, 0.019, 0.0], direction: [-1, 0, 0], length: 0.0375, spacing: 0.015}
    constraints:
      - {min: [-0.06, -0.06, -0.17], max: [0.06, 0.06, -0.07]}
    approach_distance: 0.10
    frame_offset: {xyz: [0.0, 0.0, -0.06], rpy_deg: [0, 0, 0]}
    on_request: true    # planned when named (mission.short_grasp_types): with it among "every type", the top
                        # grasp lifted 15 of the 19 library objects, against 17 without it (docs/grasp.md)
