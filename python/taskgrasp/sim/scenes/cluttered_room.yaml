# The tin can on the table in a room with obstacles around it: a shelf, a cabinet, a chair-sized
# box and a pillar, so that lidars see occlusions and planners have something to avoid.
objects:
  - {library: tin_can, xy: [1.3, 0.0]}
obstacles:
  - {name: shelf, size: [0.4, 1.2, 1.8], xy: [2.7, 1.6], yaw_deg: 0}
  - {name: cabinet, size: [0.6, 0.5, 0.9], xy: [1.4, -1.5], yaw_deg: 10}
  - {name: chair, size: [0.45, 0.45, 0.9], xy: [2.1, 0.4], yaw_deg: 25}
  - {name: pillar, size: [0.3, 0.3, 2.5], xy: [0.2, 1.8], yaw_deg: 0}
