# The mission defaults before the table top, the registration check and the fallback selector
# (commit c746cac), as an overlay on the current defaults.yaml (the line G_p -> G_f is now
# checked against W in any case). docs/mission.md compares both.
registration:
  max_free_share: 1.0
mission:
  table_obstacle: false
  fallback_selector: none
  max_pick_attempts: 4
  grasp:
    voxel: 0.015
    search:
      roll_deg: [0.0, 360.0]
      pitch_deg: {values: [0.0]}
      yaw_deg: [0.0, 360.0]
