# Two objects on the table, as in thesis figure 3.12: the tin can and the cordless drill.
objects:
  - {library: tin_can, xy: [1.3, -0.10]}
  - {library: drill, xy: [1.32, 0.12], yaw_deg: 30}
