"""Schema of the base-localisation keys (issue 19; docs/localisation.md): the SICK LMS100 on the
base front (``sensors.sick``) and the scan-to-map localiser (``localisation``). m, s, deg
(``_deg`` keys read in rad)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from taskgrasp.config.schema import NonNeg, Pos, Unit, Vec3, py, section

__all__ = ["Sick", "Localisation", "LOCALISATION_LIDARS"]

#: the scans the localiser can match: the mast Velodyne's turn, the base SICK's 2-D scan
LOCALISATION_LIDARS = ("velodyne", "sick")

Sick = section("Sick", {Annotated[float, Field(gt=0, le=360)]: "fov_deg", Pos: "resolution_deg max_range scan_rate_hz",
                        NonNeg: "min_range range_sigma", Annotated[float, Field(gt=0, le=90)]: "max_incidence_deg",
                        Vec3: "mount", float: "mount_yaw_deg"},
               "SICK LMS100 on the base front (2-D, for localisation): beams every ``resolution_deg`` over "
               "``fov_deg`` in the horizontal plane of its ``mount`` (x, y, z in B, m; yaw about z), the "
               "range model (m), scans per second.",
               checks={"min_range must be below max_range": lambda s: s.min_range < s.max_range,
                       "fov_deg / resolution_deg must give at most 100000 beams":
                           lambda s: s.fov_deg / s.resolution_deg <= 100_000})

_Lidars = tuple[Literal["velodyne", "sick"], ...]

Localisation = section(
    "Localisation",
    {py(bool): "enabled object_prior", py(Annotated[_Lidars, Field(min_length=1)]): "lidars", py(Unit): "map_min_probability",
     float: "min_height max_height", Pos: "source_leaf max_offset grid_cell sigma max_correspondence "
                                          "min_correspondence transformation_epsilon inlier_distance",
     Annotated[float, Field(ge=0, le=180)]: "max_yaw_deg", Annotated[float, Field(gt=0, le=10)]: "yaw_step_deg",
     bool: "coarse", Annotated[int, Field(ge=3, le=100)]: "normals_k",
     Annotated[int, Field(ge=1, le=100_000)]: "max_iterations min_points", Unit: "min_inlier_fraction min_information"},
    "Base localisation at every stop (issue 19): the scans of ``lidars`` matched against W's occupied "
    "leaves (probability >= ``map_min_probability``: seen hit, not merely unseen) in the height band "
    "[min_height, max_height] m; a correlative x / y / yaw search over +-``max_offset`` m / "
    "+-``max_yaw_deg`` (``grid_cell`` m, ``yaw_step_deg``, likelihood ``sigma`` m), then a planar "
    "point-to-plane ICP (``max_correspondence`` halved to ``min_correspondence`` m, ``max_iterations`` a "
    "stage); trusted with >= ``min_points`` matched points, an inlier fraction (within "
    "``inlier_distance`` m) >= ``min_inlier_fraction`` and the smallest per-inlier information eigenvalue "
    "in (x, y, yaw * 1 m) >= ``min_information``. The C++ ScanToMapParams. ``object_prior``: the modelling "
    "loop keeps a trusted localisation's pose over an object registration that is untrusted or less "
    "informed (docs/registration.md, \"The localised prior\").",
    "ScanToMapParams",
    checks={"min_height must be below max_height": lambda s: s.min_height < s.max_height,
            "min_correspondence must not exceed max_correspondence":
                lambda s: s.min_correspondence <= s.max_correspondence,
            "max_offset / grid_cell and max_yaw_deg / yaw_step_deg must be at most 1000 steps":
                lambda s: s.max_offset / s.grid_cell <= 1000 and s.max_yaw_deg / s.yaw_step_deg <= 1000})
