"""The classical methods' tuning cards: chosen on development maps, and the defaults they chose."""

import pytest

from navbench.controllers.dwa import DynamicWindow
from navbench.registry import MethodOptions, make_method
from navbench.scenarios.seeds import seed_family
from navbench.tuning_cards import card_summary, tuning_card

#: Each tuned method's default of its card's parameter.
DEFAULTS = {
    "astar": lambda: make_method("astar", MethodOptions()).options()["resolution"],
    "astar_replan": lambda: make_method("astar_replan", MethodOptions()).options()["shield_margin"],
    "dstar_lite": lambda: make_method("dstar_lite", MethodOptions()).options()["shield_margin"],
    "dwa": lambda: DynamicWindow().clearance_weight,
    "rrtstar": lambda: make_method("rrtstar", MethodOptions()).options()["default_budget"],
    "rrtconnect": lambda: make_method("rrtconnect", MethodOptions()).options()["default_budget"],
    "mppi": lambda: make_method("mppi", MethodOptions()).options()["temperature"],
}


@pytest.mark.parametrize("method", sorted(DEFAULTS))
def test_every_tuned_default_is_its_cards_choice_made_on_development_maps(method):
    card = tuning_card(method)
    assert card is not None and card["method"] == method
    assert DEFAULTS[method]() == card["chosen"]
    assert {seed_family(s["first_seed"] + s["scenarios"] - 1) for s in card["suites"]} == {
        "development"
    }
    assert {seed_family(s["first_seed"]) for s in card["suites"]} == {"development"}
    values = [c["value"] for c in card["candidates"]]
    assert card["chosen"] in values and len(values) >= 3
    best = max(card["candidates"], key=lambda c: (c["success"], c["spl"]))
    chosen = next(c for c in card["candidates"] if c["value"] == card["chosen"])
    assert best["success"] - chosen["success"] <= 0.01 and best["spl"] - chosen["spl"] <= 0.01
    assert card_summary(card)["chosen"] == card["chosen"]


def test_the_exact_methods_say_why_nothing_was_tuned():
    for method in ("optimal", "lattice"):
        card = tuning_card(method)
        assert card["tuned"] == "nothing" and card["why"]
    assert tuning_card("ppo") is None  # a learned method has its model card
