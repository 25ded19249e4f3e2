"""Model's fallback NBV selectors (mission.fallback_selector): the chain, its configuration and
its bad input."""
import pytest

from taskgrasp.config import load_config
from taskgrasp.errors import InvalidInputError, UnknownNameError
from taskgrasp.mission.model_state import next_selector, next_view_or_fallback


class FakeModeller:
    """next_view offers views only for the selectors in ``offers`` (name -> view index)."""

    def __init__(self, offers, selector="cr"):
        self.offers, self.selector = offers, selector

    def next_view(self):
        i = self.offers.get(self.selector)
        return None if i is None else (i, None)


def test_the_chain_runs_cr_then_frontier_then_random_then_ends():
    chain = ("frontier", "random")
    assert next_selector("cr", chain) == "frontier"
    assert next_selector("frontier", chain) == "random"
    assert next_selector("random", chain) is None
    assert next_selector("cr", ()) is None
    assert next_selector("random", ("frontier",)) == "frontier"  # a selector outside the chain starts it


def test_a_selector_without_views_hands_over_to_the_next_and_each_change_is_logged():
    notes = []
    m = FakeModeller({"random": 7})
    choice = next_view_or_fallback(m, ("frontier", "random"), lambda what, **kw: notes.append((what, kw)))
    assert choice == (7, None) and m.selector == "random"
    assert [kw["selector"] for _, kw in notes] == ["frontier", "random"]
    assert notes[0][1]["reason"].startswith("every CR is zero")
    assert "frontier selector" in notes[1][1]["reason"]


def test_the_first_selector_with_a_view_is_kept_and_the_end_of_the_chain_gives_none():
    m = FakeModeller({"cr": 3, "random": 9})
    assert next_view_or_fallback(m, ("frontier", "random"), lambda *a, **k: None) == (3, None)
    assert m.selector == "cr"
    m = FakeModeller({})
    assert next_view_or_fallback(m, ("frontier", "random"), lambda *a, **k: None) is None
    assert m.selector == "random"
    m = FakeModeller({"frontier": 1})
    assert next_view_or_fallback(m, (), lambda *a, **k: None) is None and m.selector == "cr"


@pytest.mark.parametrize("value, expected", [
    ("frontier", ("frontier",)), ("random", ("random",)), ("none", ()), ([], ()),
    (["random", "frontier"], ("random", "frontier")), (["frontier", "random"], ("frontier", "random")),
])
def test_fallback_selector_takes_a_name_or_a_list(value, expected):
    assert load_config(overrides={"mission": {"fallback_selector": value}}).mission.fallback_selector == expected


def test_the_default_chain_is_frontier_then_random():
    assert load_config().mission.fallback_selector == ("frontier", "random")


@pytest.mark.parametrize("value, error", [
    ("best", UnknownNameError), (["frontier", "cr"], UnknownNameError), (["none", "random"], UnknownNameError),
    (3, InvalidInputError), ({"frontier": 1}, InvalidInputError), (["random", "random"], InvalidInputError),
])
def test_bad_fallback_selectors_are_refused(value, error):
    with pytest.raises(error):
        load_config(overrides={"mission": {"fallback_selector": value}})
