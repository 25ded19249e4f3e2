mission:
  physics_check: 6
