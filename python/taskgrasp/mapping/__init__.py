"""Maps of the modelling phase: the object map M (dense occupancy of the object box)."""

from taskgrasp.mapping.object_map import CELL_STATES, ObjectMap

__all__ = ["ObjectMap", "CELL_STATES"]
