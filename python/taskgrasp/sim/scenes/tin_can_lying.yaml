# The tin can lying on its side on the table (thesis table 4.3, "tin can lying").
objects:
  - {library: tin_can, xy: [1.3, 0.0], rpy_deg: [90, 0, 0]}
