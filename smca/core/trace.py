"""The per-cycle decision trace: which agent dominated each layer, what it chose, why."""

from __future__ import annotations

from dataclasses import dataclass, field

from smca.core.action import Action, Move


@dataclass(frozen=True, slots=True)
class TraceEntry:
    """One layer's part in one cycle's decision."""

    level: str
    agent: str
    choice: str
    reason: str

    def __str__(self) -> str:
        return f"{self.level}:{self.agent} -> {self.choice} ({self.reason})"


@dataclass(slots=True)
class CycleTrace:
    """Everything the mind did in one cycle, top layer first."""

    cycle: int
    entries: list[TraceEntry] = field(default_factory=list)
    action: Action | None = None
    decision_cost: float = 0.0

    def add(self, level: str, agent: str, choice: str, reason: str) -> None:
        self.entries.append(TraceEntry(level, agent, choice, reason))

    @property
    def dominant(self) -> TraceEntry | None:
        """The highest layer's entry that chose something (the dominating agent)."""
        for entry in self.entries:
            if entry.choice != "abstain":
                return entry
        return None

    def by_level(self) -> dict[str, TraceEntry]:
        """The first (dominating) entry of each level that took part."""
        out: dict[str, TraceEntry] = {}
        for entry in self.entries:
            out.setdefault(entry.level, entry)
        return out

    def agents(self) -> list[str]:
        return [entry.agent for entry in self.entries]

    def __str__(self) -> str:
        """The cycle's move, then each layer's part top down, one per line::

        cycle 26: E <= metacontrol:affect_norms -> select q_learner (content ...)
          | learning:q_learner -> abstain (nothing to do; its layer decides)
          | reflexive:collision_guard -> move E (step is free)
        """
        move = self.action.move.name if self.action else Move.STAY.name
        steps = "\n  | ".join(str(e) for e in self.entries)
        return f"cycle {self.cycle}: {move} <= {steps}"
