"""Schema training: K-lines that remember which controller succeeded in which situation.

After each cycle that went well (score gained, fed: energy rose, which only food
does, or cured) the agent that was in control is credited in the situation the cycle
started from; after one that went badly (fell ill) it is debited. Eating counts: the
eat agent's success is a meal, and a memory that only credits collecting would send a
starving robot after ore. In a later situation with the same signature
whose best controller has ``min_support`` net successes (and a clear lead), the K-line
re-activates that controller. K-lines outlive episodes: they are what the mind
learned. Default numbers are ours.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from typing import Any, ClassVar

from smca.core import MindState, Percept, Proposal
from smca.core.tunable import Cycles, Probability, Tunable
from smca.deliberative.situation import STANDARD_BDI_AGENTS
from smca.metacognition.monitor import MetacognitiveAgent
from smca.metacognition.situation import SITUATIONS, situation

CONTROLLERS: tuple[str, ...] = STANDARD_BDI_AGENTS
"""The controllers K-lines remember: the standard BDI agents."""


class SchemaTraining(MetacognitiveAgent):
    """Remembers what worked where (K-lines) and re-activates it in similar situations."""

    tunable: ClassVar[tuple[str, ...]] = ("min_support", "lead")
    learns_across_episodes: ClassVar[bool] = True
    """K-lines outlive episodes (see :func:`smca.minds.learns`)."""
    reads_trace: ClassVar[bool] = True
    min_support = Tunable(Cycles)
    lead = Tunable(Probability)

    def __init__(
        self,
        name: str | None = None,
        *,
        controllers: Sequence[str] = CONTROLLERS,
        min_support: int = 5,
        lead: float = 0.6,
        dominates: Sequence[str] | None = None,
        **kw: Any,
    ) -> None:
        controllers = tuple(controllers)
        targets = ["affect_norms", *controllers] if dominates is None else dominates
        super().__init__(name, dominates=targets, **kw)
        self.controllers = controllers
        self.min_support = min_support
        self.lead = lead
        self.klines: dict[tuple[str, ...], Counter[str]] = {}
        self._before: tuple[tuple[str, ...], Percept] | None = None

    def reset(self) -> None:
        self._before = None

    def kline_vocabulary(self) -> tuple[frozenset[tuple[str, ...]], frozenset[str]]:
        """The signatures a K-line may have and the controllers it may name: what a
        checkpoint's K-lines are checked against (so they stay as small as a run's)."""
        return SITUATIONS, frozenset(self.controllers)

    def _controller(self, state: MindState) -> str | None:
        trace = state.last_trace
        if trace is None:
            return None
        for entry in trace.entries:
            if entry.agent in self.controllers and entry.choice != "abstain":
                return entry.agent
        return None

    def perceive(self, percept: Percept, state: MindState) -> None:
        if self._before is not None:
            signature, before = self._before
            controller = self._controller(state)
            if controller is not None:
                gained = percept.score > before.score
                fed = percept.energy > before.energy
                cured = before.diseased and not percept.diseased
                fell_ill = percept.diseased and not before.diseased
                if gained or fed or cured or fell_ill:
                    line = self.klines.setdefault(signature, Counter())
                    line[controller] += -1 if fell_ill else 1
        self._before = (situation(percept), percept)

    def recall(self, signature: tuple[str, ...]) -> tuple[str, int] | None:
        """The controller a K-line would re-activate in ``signature``, with its support."""
        line = self.klines.get(signature)
        if not line:
            return None
        (best, support), *rest = line.most_common(2) + [("", 0)]
        total = sum(max(v, 0) for v in line.values())
        if support < self.min_support or total == 0 or support / total < self.lead:
            return None
        return best, support

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        signature = situation(percept)
        recalled = self.recall(signature)
        if recalled is None or recalled[0] not in state.agents:
            return None
        controller, support = recalled
        return Proposal.select(
            controller,
            f"K-line: in {'/'.join(signature)} {controller} succeeded {support} times",
        )
