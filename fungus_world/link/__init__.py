"""The paper's two-robot link: A learns its transmit power, B learns where to stand.

``run_link(LinkConfig(), "madqrl", seed=0, iterations=10).summary()`` runs it; the
``random`` policy is the uniform baseline on the same channel.
"""

from fungus_world.link.config import (
    DEFAULT_LINK_RADIO,
    LEARNER_KINDS,
    LearnerOverrides,
    LinkConfig,
    default_learner_config,
    default_quantiser,
)
from fungus_world.link.result import SLOT_ARRAYS, LinkResult, window_summary
from fungus_world.link.scenario import (
    POLICIES,
    SUMMARY_KEYS,
    LinkScenario,
    link_summary,
    run_link,
)

__all__ = [
    "DEFAULT_LINK_RADIO",
    "LEARNER_KINDS",
    "POLICIES",
    "SLOT_ARRAYS",
    "SUMMARY_KEYS",
    "LearnerOverrides",
    "LinkConfig",
    "LinkResult",
    "LinkScenario",
    "default_learner_config",
    "default_quantiser",
    "link_summary",
    "run_link",
    "window_summary",
]
