"""The mission's clock and event log (thesis 4.8.2, tables 4.4 / 4.5).

The clock keeps the thesis's columns: compute time by bucket (wall seconds measured around the
planners: ``base_planning``, ``nbv_planning``, ``pick_planning``, ``grasp_planning``,
``clear_room_planning`` (the survey's IK, arm plans and exploration stops) and ``other`` for perception, registration and mapping) and motion time (the simulated seconds the
backend reports for base, arm, gripper and lidar motion). The simulator's own work (ray
casting, MuJoCo) runs inside the backend and is not the robot's compute: it is kept apart as
``simulation`` and left out of the run time. ``total_run_s`` = compute + motion.

Every event is stamped with the mission time so far (``t_s``, s) and names its state.
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Iterator

__all__ = ["MissionClock", "EventLog", "COMPUTE_BUCKETS"]

COMPUTE_BUCKETS = ("base_planning", "nbv_planning", "pick_planning", "grasp_planning", "clear_room_planning", "other")


@dataclass
class MissionClock:
    """Compute seconds per bucket, motion seconds, simulator seconds."""

    compute: dict[str, float] = field(default_factory=lambda: {b: 0.0 for b in COMPUTE_BUCKETS})
    motion_s: float = 0.0
    simulation_s: float = 0.0
    _start: float = field(default_factory=time.perf_counter)
    _open: float = 0.0  # seconds already booked inside measure() blocks

    @contextmanager
    def measure(self, bucket: str) -> Iterator[None]:
        """Books the wall time of the block to ``bucket`` (a compute bucket or "simulation")."""
        if bucket not in self.compute and bucket != "simulation":
            raise KeyError(f"unknown clock bucket {bucket!r}")
        t0 = time.perf_counter()
        try:
            yield
        finally:
            dt = time.perf_counter() - t0
            self._open += dt
            if bucket == "simulation":
                self.simulation_s += dt
            else:
                self.compute[bucket] += dt

    def add_motion(self, seconds: float) -> None:
        self.motion_s += max(0.0, float(seconds))

    def settle(self) -> None:
        """Books the wall time spent outside any measure() block to ``other``."""
        elapsed = time.perf_counter() - self._start
        unbooked = elapsed - self._open
        if unbooked > 0:
            self.compute["other"] += unbooked
            self._open += unbooked

    @property
    def compute_s(self) -> float:
        return float(sum(self.compute.values()))

    def now(self) -> float:
        """Mission time so far (s): compute and motion."""
        self.settle()
        return self.compute_s + self.motion_s


class EventLog:
    """State changes and notable events, in order."""

    def __init__(self, clock: MissionClock) -> None:
        self.clock = clock
        self.events: list[dict[str, Any]] = []
        self.state = "start"

    def transition(self, to: str, reason: str, **data: Any) -> None:
        """The state machine enters ``to`` because of ``reason`` (words); ``data``: JSON-ready
        fields of the event besides (the Pick failure's class)."""
        ev = {"t_s": round(self.clock.now(), 4), "kind": "transition", "from": self.state, "to": to, "reason": reason}
        ev.update(data)
        self.events.append(ev)
        self.state = to

    def note(self, what: str, **data: Any) -> None:
        """Something that happened in the current state (JSON-ready ``data``)."""
        ev = {"t_s": round(self.clock.now(), 4), "kind": "event", "state": self.state, "what": what}
        ev.update(data)
        self.events.append(ev)
