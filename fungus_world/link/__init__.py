"""The paper's two-robot link: A picks its transmit power, B (the receiver) where to stand.

``run_link(LinkConfig(), "madqrl", seed=0, iterations=10).summary()`` runs one arm;
:data:`ARMS` names them all (learners, full power, random) on the same channel.
``run_link_seeds(config, arm, seeds, iterations)`` runs many seeds of an arm as one
batch, each seed's result its own ``run_link``'s.
"""

from fungus_world.link.config import (
    DEFAULT_LINK_RADIO,
    LINK_LEARNING,
    LINK_PRESETS,
    LearnerOverrides,
    LinkConfig,
)
from fungus_world.link.presets import PRESETS, deep_merge
from fungus_world.link.result import SLOT_ARRAYS, LinkResult, window_summary
from fungus_world.link.scenario import (
    ARMS,
    POLICIES,
    SUMMARY_KEYS,
    LinkScenario,
    LinkSlotState,
    arm_policy,
    link_summary,
    run_link,
)
from fungus_world.link.seeds import LinkSeeds, run_link_seeds
from fungus_world.radio_learning import (
    LEARNER_KINDS,
    MADQRLLearning,
    RadioLearning,
    RoleLearning,
    TableLearning,
    TableSettings,
)

__all__ = [
    "ARMS",
    "DEFAULT_LINK_RADIO",
    "LEARNER_KINDS",
    "LINK_LEARNING",
    "LINK_PRESETS",
    "POLICIES",
    "PRESETS",
    "SLOT_ARRAYS",
    "SUMMARY_KEYS",
    "LearnerOverrides",
    "LinkConfig",
    "LinkResult",
    "LinkScenario",
    "LinkSeeds",
    "LinkSlotState",
    "MADQRLLearning",
    "RadioLearning",
    "RoleLearning",
    "TableLearning",
    "TableSettings",
    "arm_policy",
    "deep_merge",
    "link_summary",
    "run_link",
    "run_link_seeds",
    "window_summary",
]
