"""The per-cycle decision trace: which agent dominated each layer, what it chose, why."""

from __future__ import annotations

from dataclasses import dataclass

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


class CycleTrace:
    """Everything the mind did in one cycle, top layer first.

    A cycle notes its entries as plain tuples; ``entries`` turns them into
    :class:`TraceEntry` objects when first read (most cycles' traces are never read).
    """

    __slots__ = ("cycle", "_rows", "_entries", "action", "decision_cost")

    def __init__(
        self,
        cycle: int,
        entries: list[TraceEntry] | None = None,
        action: Action | None = None,
        decision_cost: float = 0.0,
    ) -> None:
        self.cycle = cycle
        self._rows: list[tuple[str, str, str, str]] = []
        self._entries = list(entries) if entries is not None else None
        self.action = action
        self.decision_cost = decision_cost

    def add(self, level: str, agent: str, choice: str, reason: str) -> None:
        if self._entries is not None:
            self._entries.append(TraceEntry(level, agent, choice, reason))
        else:
            self._rows.append((level, agent, choice, reason))

    @property
    def entries(self) -> list[TraceEntry]:
        """One :class:`TraceEntry` per layer's part, in the order they took part."""
        if self._entries is None:
            self._entries = [TraceEntry(*row) for row in self._rows]
            self._rows = []
        return self._entries

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, CycleTrace):
            return NotImplemented
        return (self.cycle, self.entries, self.action, self.decision_cost) == (
            other.cycle,
            other.entries,
            other.action,
            other.decision_cost,
        )

    __hash__ = None  # type: ignore[assignment]  # mutable, as the dataclass was

    def __repr__(self) -> str:
        return (
            f"CycleTrace(cycle={self.cycle!r}, entries={self.entries!r}, "
            f"action={self.action!r}, decision_cost={self.decision_cost!r})"
        )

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
