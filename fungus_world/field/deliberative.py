"""The field robots' deliberative layer: BDI agents over what the robot knows of the field.

Beliefs are the percept's: the battery, the cells the robot's crew knows are ready for
its task (``extras["known_tasks"]``) and the nearest charger. Two desires compete, as in
SMCA's BDI layer (the paper, section II: "BDI agents utilise the reactive and reflexive
agents to satisfy the job assigned"):

- **recharge** dominates when the battery would not cover the drive to the nearest
  charger plus a reserve, or it is below ``low_battery`` (ours);
- **work** otherwise: among the known ready cells the utility is
  ``1 - path_cost * steps``; the robot commits to the best (its intention) and keeps it
  until the cell is done or no longer ready, or another beats it by ``switch_margin``.
  With no known ready cell it waits where it is (``wait_when_idle``, ours): in the field
  a robot learns of ready cells only from messages (its root task's cells are always
  known), so driving about finds nothing and costs a cell's drive a slot.

Each step is carried out through the society: on the target the reactive ``work_cell``
agent works it, in view the reactive ``seek_task`` steers, otherwise the BDI agent steps
toward the target and the reflexive guard keeps the move legal; recharging hands over to
the reactive ``recharge`` agent.
"""

from __future__ import annotations

from typing import Any, ClassVar

from smca.core import Agent, MindState, Move, Percept, Proposal

INTENTION = "field_bdi.intention"
"""state.memory key: the committed target cell (absolute row, col) or None."""


def _steps(offset: tuple[int, int]) -> int:
    return max(abs(offset[0]), abs(offset[1]))


def _best_first(option: tuple[float, tuple[int, int]]) -> tuple[float, tuple[int, int]]:
    return -option[0], option[1]


def _toward(offset: tuple[int, int]) -> Move:
    dr = (offset[0] > 0) - (offset[0] < 0)
    dc = (offset[1] > 0) - (offset[1] < 0)
    return Move.from_offset(dr, dc)


class FieldBDI(Agent):
    """Base of the field's BDI agents (level "deliberative")."""

    level: ClassVar[str] = "deliberative"
    tunable: ClassVar[tuple[str, ...]] = (
        "path_cost",
        "switch_margin",
        "reserve_fraction",
        "low_battery",
    )

    def __init__(
        self,
        name: str | None = None,
        *,
        path_cost: float = 0.1,
        switch_margin: float = 0.2,
        reserve_fraction: float = 0.1,
        low_battery: float = 0.3,
        resume_battery: float = 0.95,
        move_energy_per_cell_j: float = 0.0,
        wait_when_idle: bool = True,
        **kw: Any,
    ) -> None:
        kw.setdefault("dominates", ("recharge", "work_cell", "seek_task"))
        self.wait_when_idle = bool(wait_when_idle)
        super().__init__(name, **kw)
        self.path_cost = path_cost
        self.switch_margin = switch_margin
        self.reserve_fraction = reserve_fraction
        self.low_battery = low_battery
        self.resume_battery = resume_battery
        self.move_energy_per_cell_j = move_energy_per_cell_j

    def must_recharge(self, percept: Percept) -> bool:
        """The recharge desire: the battery would not cover the way to a charger plus the
        reserve, or it is low."""
        if percept.energy_fraction <= self.low_battery:
            return True
        charger = percept.extras.get("nearest_charger")
        if charger is None:
            return False
        need = _steps(charger) * self.move_energy_per_cell_j
        need += self.reserve_fraction * percept.energy_cap
        return percept.energy < need


class BDIRecharge(FieldBDI):
    """Pursues the recharge desire through the reactive ``recharge`` agent."""

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        charging = bool(state.memory.get(self.name, False))
        if charging:
            charging = percept.energy_fraction < self.resume_battery
        else:
            charging = state.delegated or self.must_recharge(percept)
        state.memory[self.name] = charging
        if not charging:
            return None
        state.memory[INTENTION] = None  # a recharge drops the work intention
        return Proposal.select("recharge", f"recharge desire at {percept.energy_fraction:.0%}")


class BDIWork(FieldBDI):
    """Pursues the work desire: commits to the best known ready cell and goes there."""

    def options(self, percept: Percept) -> list[tuple[float, tuple[int, int]]]:
        """(utility, absolute cell) of every known ready cell, best first."""
        row, col = percept.position
        cost = self.path_cost
        out = [
            (1.0 - cost * max(abs(dr), abs(dc)), (row + dr, col + dc))
            for dr, dc in percept.extras.get("known_tasks", ())
        ]
        out.sort(key=_best_first)
        return out

    def appraise(
        self, percept: Percept
    ) -> tuple[tuple[float, tuple[int, int]] | None, dict[tuple[int, int], float]]:
        """The best of :meth:`options` (None without any) and the utility of each known
        ready cell, kept while the robot's cell, its known work and the path cost stay
        as they were (a robot waits or works on one cell for many slots)."""
        known = percept.extras.get("known_tasks", ())
        key = (percept.position, self.path_cost)
        memo = getattr(self, "_appraisal", None)
        if memo is not None and memo[1] == key and (memo[0] is known or memo[0] == known):
            return memo[2], memo[3]
        row, col = percept.position
        cost = self.path_cost
        utility_of = {(row + dr, col + dc): 1.0 - cost * max(abs(dr), abs(dc)) for dr, dc in known}
        best = None
        if utility_of:  # options()'s first: the most utility, then the lowest cell
            top = max(utility_of.values())
            best = (top, min(cell for cell, u in utility_of.items() if u == top))
        self._appraisal = (known, key, best, utility_of)
        return best, utility_of

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        best_option, utility_of = self.appraise(percept)
        if best_option is None:
            state.memory[INTENTION] = None
            if self.wait_when_idle:
                return Proposal.act(Move.STAY, "no known work: waiting for word of some")
            return None  # nothing known: the reactive and reflexive layers explore
        target = state.memory.get(INTENTION)
        best_u, best = best_option
        why = "committed"
        if target not in utility_of:
            target, why = best, "new intention" if target is None else "target no longer ready"
        elif best != target and best_u > utility_of[target] + self.switch_margin:
            target, why = best, "better option"
        state.memory[INTENTION] = target
        offset = (target[0] - percept.position[0], target[1] - percept.position[1])
        if offset == (0, 0):
            return Proposal.select("work_cell", f"{why}: on the target {target}")
        if percept.extras.get("nearest_task") == offset and _steps(offset) <= percept.radius:
            return Proposal.select("seek_task", f"{why}: {target} in view")
        reason = f"{why}: {target}, {_steps(offset)} steps, utility {utility_of[target]:.2f}"
        return Proposal.act(_toward(offset), reason)


def field_deliberative_agents(**settings: Any) -> list[Agent]:
    """The field's BDI society in priority order (recharge before work)."""
    return [BDIRecharge("bdi_recharge", **settings), BDIWork("bdi_work", **settings)]
