"""Each layer package offers its standard agents and the classes to extend it by."""

from __future__ import annotations

import importlib

import pytest

from smca.core import LEVELS, Agent
from smca.minds import standard_layer

EXTENSION_POINTS = {
    "reflexive": ("ReflexiveAgent", "MoveRelative"),
    "reactive": ("ReactiveAgent", "SeekKind"),
    "deliberative": ("DeliberativeAgent", "BDICollect", "BDIParameters"),
    "learning": ("LearningAgent", "Learner", "register_learner"),
    "metacontrol": ("MetacontrolAgent", "AffectNorms"),
    "metacognition": ("MetacognitiveAgent", "Monitor"),
}


@pytest.mark.parametrize("level", LEVELS)
def test_each_layer_package_exports_standard_agents_and_its_extension_points(level):
    package = importlib.import_module(f"smca.{level}")
    assert "standard_agents" in package.__all__
    first, second = package.standard_agents(), package.standard_agents()
    assert first and all(isinstance(agent, Agent) and agent.level == level for agent in first)
    assert not set(map(id, first)) & set(map(id, second))  # fresh agents each call
    assert [a.name for a in first] == [a.name for a in standard_layer(level)]
    for name in EXTENSION_POINTS[level]:
        assert name in package.__all__ and getattr(package, name) is not None


def test_the_top_package_offers_the_first_names_a_user_needs():
    import smca
    from smca import Agent, Layer, Mind, Move, Percept, Proposal, build_mind

    assert {"Agent", "Layer", "Mind", "Move", "Percept", "Proposal", "build_mind"} <= set(
        smca.__all__
    )
    mind = build_mind("reactive")
    assert isinstance(mind, Mind) and all(isinstance(layer, Layer) for layer in mind.layers)
    assert Agent and Move.E and Percept and Proposal
    with pytest.raises(AttributeError, match="no attribute 'Brain'"):
        smca.Brain  # noqa: B018


def test_moves_are_listed_once_in_code_order():
    from smca.core import MOVES, Move

    assert MOVES == tuple(Move) and all(MOVES[code] is Move(code) for code in range(9))
