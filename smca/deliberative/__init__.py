"""The deliberative (BDI) layer: beliefs, desires and intentions over a remembered map.

Beliefs remember what was seen in world coordinates; energy thresholds choose the
dominant desire (cure, eat, collect, explore); the artificial-economics utility
``value - path_cost * path_length - risk`` filters the options; A* over the believed
map plans the route; and each step is carried out by the lower layers: the reactive
seeker when the target is in view, a reflexive mover along the A* path otherwise.

Extension points: :class:`DeliberativeAgent` (a desire of one's own) and
:class:`BDICollect` (collect named kinds), with :class:`BDIParameters` shared by the
layer; :func:`standard_agents` is the standard layer.
"""

from smca.core import Agent
from smca.deliberative.agents import (
    HARM_AVOIDER,
    MOVERS,
    BDICollect,
    BDICollectCrystal,
    BDICollectGoldenOre,
    BDICollectOre,
    BDICure,
    BDIEat,
    BDIExplore,
    DeliberativeAgent,
    bdi_name,
    deliberative_agents,
    mover_for,
)
from smca.deliberative.beliefs import BELIEFS_KEY, Beliefs, Cell, Revision, current_beliefs
from smca.deliberative.deliberation import Deliberation, deliberate
from smca.deliberative.desires import (
    CURE,
    EAT,
    EXPLORE,
    FOOD,
    HEAL,
    DesireChoice,
    best_food,
    choose_desire,
    collect_desire,
    collectables,
    desire_kinds,
    desire_of,
)
from smca.deliberative.intentions import (
    DONE,
    DROPPED,
    INTENTION_KEY,
    LOG_KEY,
    REPLANNED,
    Intention,
    Reconsideration,
    commit,
    current_intention,
    drop,
    reconsiderations,
    replan,
)
from smca.deliberative.parameters import PARAMETER_NAMES, BDIParameters
from smca.deliberative.planning import PLANNER_KEY, Plan, Planner, mind_planner, path_cost
from smca.deliberative.utility import (
    Option,
    chebyshev,
    kind_value,
    path_risk,
    rank,
    upper_bound,
    utility,
)


def standard_agents(params: BDIParameters | None = None) -> list[Agent]:
    """A fresh standard deliberative layer in priority order, sharing ``params``."""
    return deliberative_agents(params)


__all__ = [
    "BELIEFS_KEY",
    "CURE",
    "DONE",
    "DROPPED",
    "EAT",
    "EXPLORE",
    "FOOD",
    "HARM_AVOIDER",
    "HEAL",
    "INTENTION_KEY",
    "LOG_KEY",
    "MOVERS",
    "PARAMETER_NAMES",
    "PLANNER_KEY",
    "REPLANNED",
    "BDICollect",
    "BDICollectCrystal",
    "BDICollectGoldenOre",
    "BDICollectOre",
    "BDICure",
    "BDIEat",
    "BDIExplore",
    "BDIParameters",
    "Beliefs",
    "Cell",
    "DeliberativeAgent",
    "Deliberation",
    "DesireChoice",
    "Intention",
    "Option",
    "Plan",
    "Planner",
    "Reconsideration",
    "Revision",
    "bdi_name",
    "best_food",
    "chebyshev",
    "choose_desire",
    "collect_desire",
    "collectables",
    "commit",
    "current_beliefs",
    "current_intention",
    "deliberate",
    "deliberative_agents",
    "desire_kinds",
    "desire_of",
    "drop",
    "kind_value",
    "mind_planner",
    "mover_for",
    "path_cost",
    "path_risk",
    "rank",
    "reconsiderations",
    "replan",
    "standard_agents",
    "upper_bound",
    "utility",
]
