# The Clear Room stand-in that reads the scene (docs/mission.md, "Clear Room"):
#   python -m taskgrasp.experiments.missions --config docs/experiments/tour_clear_room.yaml ...
mission:
  clear_room:
    mode: tour
