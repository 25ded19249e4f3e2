"""Pick's laser servoing acts on the correction scan's trust verdict (docs/mission.md): a
registration that cannot be trusted after the retry is refused, names its reason in the log, and
moves no grasp."""

import dataclasses

from taskgrasp.mission import PickFailure
from taskgrasp.modelling import ObjectModeller, ScanDrop
from taskgrasp.simulation import simulated_mission


def test_an_untrusted_correction_scan_moves_no_grasp(monkeypatch):
    real = ObjectModeller.align_scan
    seen = []

    def untrusted_first(self, *args, **kwargs):
        aligned = real(self, *args, **kwargs)
        seen.append(aligned)
        # The first correction scan's verdict, as if its registration had matched too little.
        return dataclasses.replace(aligned, refused=ScanDrop.low_overlap) if len(seen) == 1 else aligned

    monkeypatch.setattr(ObjectModeller, "align_scan", untrusted_first)
    res = simulated_mission("tin_can", base_error=(0.15, 5.0), seed=1).run()
    events = res.events
    servo = [i for i, e in enumerate(events) if e.get("what") == "laser servoing"]
    assert servo and events[servo[0]]["refused"] == "low_overlap"
    assert "trust" in events[servo[0]] and "retried" in events[servo[0]]
    # Nothing was corrected, planned or executed with that scan: the attempt ends there.
    until_next = events[servo[0] + 1:(servo[1] if len(servo) > 1 else len(events))]
    whats = [e.get("what") for e in until_next]
    assert "pose corrected" not in whats and "grasp and lift" not in whats
    back = [e for e in until_next if e["kind"] == "transition" and e["from"] == "pick"]
    assert back and "not trusted (low_overlap" in back[0]["reason"] and "no correction applied" in back[0]["reason"]
    assert back[0]["failure"] == PickFailure.laser_servoing and back[0]["grip"] is None
    # A later correction scan that is trusted is used as before.
    if len(servo) > 1:
        assert events[servo[1]]["refused"] is None
