"""The learners of many minds served as stacked computations, the minds left as they are.

A learner is reached only inside its agent's cycle: :meth:`LearningAgent.propose
<smca.learning.agent.LearningAgent.propose>` first closes the previous choice
(``learner.observe``: the replay write and C SGD steps), then asks for the next one
(``learner.act``: a forward pass on the weights those steps left), and the mind's
arbitration goes on with that action. To step the learners of many minds (the robots of
many seeds) as one computation, the cycle has to stop at the learner and resume once the
stacked step has run, without a mind of its own for batches.

:class:`LearnerHub` does that with greenlets: :meth:`LearnerHub.run` runs each call
(a robot's ``mind.decide(percept)``) in a greenlet of its own. Each MADQRL learner is
replaced by a :class:`HubLearner`, a stand-in with the learner's protocol backed by one
row of a :class:`~smca.learning.stacked.StackedMADQRL`; its ``observe`` and its greedy
forward pass hand the request to the hub and switch back to it. When every greenlet has
finished or is waiting, the hub serves the waiting requests of each stack as one stacked
``observe`` (or ``greedy``) over the waiting rows (the others untouched) and resumes the
waiting greenlets in their order, each with its own reply. An exploring choice needs no
network, so ``act`` draws it from the learner's generator in place, as the learner does.

Why it is exact: every learner's calls still come in its own order, each served by the
stack's bit-for-bit equal step (:mod:`smca.learning.stacked.madqrl`), and learners share
no state, so in which order the hub serves different learners changes no number. The
stand-ins check what the learner checks before any state changes (an action out of range,
an observation that is not finite) and raise its error inside the agent's call, so a
misbehaving agent stops the run with the :class:`~smca.core.AgentError` of its own robot.

Why greenlets: a thread per mind would pay the interpreter lock's hand-over (tens of
microseconds) at each of the 4 switches a robot makes a slot; a generator cannot suspend
from inside the nested calls of ``Mind.decide`` without rewriting every layer as one;
a greenlet switch costs about a microsecond and leaves the minds' code untouched.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Sequence
from typing import Any, TypeVar

import numpy as np
from greenlet import getcurrent, greenlet

from smca.core.tunable import PositiveFloat, Probability, Tunable, check_value
from smca.learning.madqrl import MADQRLLearner
from smca.learning.protocol import Learner, action_error
from smca.learning.stacked.madqrl import StackedMADQRL

T = TypeVar("T")


def stackable(learner: Any) -> bool:
    """Whether the hub stacks ``learner``: a MADQRL learner whose update runs in numpy
    (the paper preset's plain SGD), where the stack is its learner bit for bit."""
    return isinstance(learner, MADQRLLearner) and learner.config.compute == "numpy"


class HubLearner:
    """Learner ``index`` of ``stack``, served through ``hub``: the :class:`Learner`
    protocol, with ``learning_rate`` and ``epsilon`` of its own."""

    epsilon = Tunable(Probability | None)

    def __init__(self, hub: LearnerHub, stack: StackedMADQRL, index: int, learner: Any) -> None:
        self.hub, self.stack, self.index = hub, stack, index
        self.config = learner.config
        self.n_actions = learner.n_actions
        self.epsilon = learner.epsilon
        self._learning_rate = learner.learning_rate
        self._offset, self._inv_scale = learner._offset, learner._inv_scale  # for the checks

    # --- the protocol's state --------------------------------------------------------

    @property
    def steps(self) -> int:
        return int(self.stack.steps[self.index])

    @steps.setter
    def steps(self, value: int) -> None:
        self.stack.steps[self.index] = value

    @property
    def learning_rate(self) -> float:
        return self._learning_rate

    @learning_rate.setter
    def learning_rate(self, value: float) -> None:
        self._learning_rate = check_value(PositiveFloat, value, "learning_rate")

    @property
    def current_epsilon(self) -> float:
        if self.epsilon is not None:
            return self.epsilon
        return self.stack.current_epsilon(self.index)  # the stack's own override stays None

    # --- acting and learning ---------------------------------------------------------

    def act(self, observation: np.ndarray) -> int:
        """As :meth:`MADQRLLearner.act`: the exploration draw here, the greedy choice
        from the hub."""
        epsilon = self.current_epsilon
        stack, i = self.stack, self.index
        stack.steps[i] += 1
        rng = stack.rngs[i]
        if rng.random() < epsilon:
            return int(rng.integers(self.n_actions))
        return self.greedy(observation)

    def greedy(self, observation: np.ndarray) -> int:
        MADQRLLearner._normalised(self, observation)  # the learner's own check and message
        return int(self.hub.request(self, "greedy", (observation,)))

    def observe(
        self,
        observation: np.ndarray,
        action: int,
        reward: float,
        next_observation: np.ndarray,
        done: bool = False,
    ) -> float | None:
        if not 0 <= action < self.n_actions:
            raise action_error(action, self.n_actions)
        MADQRLLearner._normalised(self, observation)
        MADQRLLearner._normalised(self, next_observation)
        return self.hub.request(
            self, "observe", (observation, int(action), float(reward), next_observation, done)
        )

    def begin_episode(self) -> None:
        self.stack.history[self.index] = 0.0

    def q_values(self, observation: np.ndarray) -> np.ndarray:
        stack = self.stack
        rows = np.zeros((stack.n_seeds, len(self._offset)))
        rows[self.index] = observation
        return stack.q_values(rows, self.hub.mask(stack, [self.index]))[self.index]

    def finite(self) -> bool:
        return bool(self.stack.finite()[self.index])

    # --- memory and checkpoints ------------------------------------------------------

    def memory_breakdown(self) -> dict[str, int]:
        return self.stack.memory_breakdown(self.index)

    def memory_bytes(self) -> int:
        return self.stack.memory_bytes(self.index)

    def read_out(self) -> MADQRLLearner:
        """This learner as an ordinary :class:`MADQRLLearner` holding a copy of its
        whole state (to save, measure or continue alone)."""
        learner = self.stack.learner(self.index)
        learner.learning_rate = self.learning_rate
        learner.epsilon = self.epsilon
        return learner

    def save(self, path) -> None:
        self.read_out().save(path)

    @classmethod
    def load(cls, path) -> MADQRLLearner:
        """A checkpoint loads as the ordinary learner it was saved from."""
        return MADQRLLearner.load(path)


class LearnerHub:
    """Stand-ins for ``learners``, served as stacks from the greenlets of :meth:`run`.

    Args:
        learners: any learners; the :func:`stackable` ones get a :class:`HubLearner`
            (taking over their whole state), the others stand for themselves and are
            called directly.
        groups: one key per learner: stackable learners of one key and one config (but
            for the seed) share a stack. Default: one stack per config. Learners that
            usually wait together belong in one stack (a stack whose rows all wait is
            stepped on views of its rows, in blocks; a part of it is gathered first).
    """

    def __init__(
        self, learners: Sequence[Learner], groups: Sequence[Hashable] | None = None
    ) -> None:
        learners = list(learners)
        if groups is not None and len(groups) != len(learners):
            raise ValueError(f"{len(groups)} group keys for {len(learners)} learners")
        members: dict[Hashable, list[int]] = {}
        for j, learner in enumerate(learners):
            if stackable(learner):
                config = learner.config.model_dump_json(exclude={"seed"})
                group = None if groups is None else groups[j]
                # a stack takes one learning rate and epsilon override from its learners
                key = (config, group, learner.learning_rate, learner.epsilon)
                members.setdefault(key, []).append(j)
        self.stand_ins: list[Any] = list(learners)
        self.stacks: list[StackedMADQRL] = []
        for rows in members.values():
            stack = StackedMADQRL.from_learners([learners[j] for j in rows])
            self.stacks.append(stack)
            for i, j in enumerate(rows):
                self.stand_ins[j] = HubLearner(self, stack, i, learners[j])
        self._main: greenlet | None = None
        self.rounds = 0  # times the hub served its waiting requests
        self.served = 0  # requests served in those rounds

    @staticmethod
    def mask(stack: StackedMADQRL, rows: Sequence[int]) -> np.ndarray:
        mask = np.zeros(stack.n_seeds, bool)
        mask[list(rows)] = True
        return mask

    def read_out(self) -> list[Any]:
        """Every learner as an ordinary one holding its state now (the unstacked ones
        as they are)."""
        return [x.read_out() if isinstance(x, HubLearner) else x for x in self.stand_ins]

    # --- the rendezvous --------------------------------------------------------------

    def run(self, calls: Sequence[Callable[[], T]]) -> list[T]:
        """Each call's result, the calls run as greenlets whose learners' requests are
        served together; an exception a call raises propagates from here (the calls
        not finished are abandoned)."""
        if self._main is not None:
            raise RuntimeError("LearnerHub.run is not reentrant")
        main = self._main = getcurrent()
        workers = [greenlet(call, parent=main) for call in calls]
        results: list[Any] = [None] * len(workers)
        waiting: list[tuple[int, tuple]] = []
        try:
            for k, worker in enumerate(workers):
                self._resume(k, worker, worker.switch, (), results, waiting)
            while waiting:
                batch, waiting = waiting, []
                replies = self._serve([request for _, request in batch])
                for (k, _), reply in zip(batch, replies, strict=True):
                    worker = workers[k]
                    if isinstance(reply, BaseException):
                        self._resume(k, worker, worker.throw, (reply,), results, waiting)
                    else:
                        self._resume(k, worker, worker.switch, (reply,), results, waiting)
        finally:
            self._main = None
        return results

    @staticmethod
    def _resume(k, worker, how, args, results, waiting) -> None:
        out = how(*args)
        if worker.dead:
            results[k] = out
        else:
            waiting.append((k, out))

    def request(self, learner: HubLearner, kind: str, args: tuple) -> Any:
        """Hand ``kind`` ("observe", "greedy") of ``learner`` to the hub and wait for it
        (served at once outside :meth:`run`)."""
        main = self._main
        if main is None or getcurrent() is main:
            reply = self._serve([(learner, kind, args)])[0]
            if isinstance(reply, BaseException):
                raise reply
            return reply
        return main.switch((learner, kind, args))

    def _serve(self, requests: list[tuple]) -> list[Any]:
        """The replies to ``requests``, each stack's observes (per learning rate) and
        greedy passes as one call; an error of a call is the reply of each of its
        requests (the first one raises it in its robot's agent, and the run ends)."""
        self.rounds += 1
        self.served += len(requests)
        replies: list[Any] = [None] * len(requests)
        calls: dict[tuple, list[int]] = {}
        for n, (learner, kind, _) in enumerate(requests):
            lr = learner.learning_rate if kind == "observe" else None
            calls.setdefault((id(learner.stack), kind, lr), []).append(n)
        for (_, kind, lr), members in calls.items():
            stack = requests[members[0]][0].stack
            try:
                if kind == "observe":
                    self._observe(stack, lr, [requests[n] for n in members], members, replies)
                else:
                    self._greedy(stack, [requests[n] for n in members], members, replies)
            except Exception as error:  # noqa: BLE001 - handed to the robots that asked
                for n in members:
                    replies[n] = error
        return replies

    def _observe(self, stack, lr, requests, members, replies) -> None:
        s = stack.n_seeds
        rows = [learner.index for learner, _, _ in requests]
        d = stack._offset.shape[0]
        obs, nxt = np.zeros((s, d)), np.zeros((s, d))
        actions, rewards, dones = np.zeros(s, np.int64), np.zeros(s), np.zeros(s, np.float32)
        for i, (_, _, (o, a, r, n, done)) in zip(rows, requests, strict=True):
            obs[i], actions[i], rewards[i], nxt[i], dones[i] = o, a, r, n, done
        stack.learning_rate = lr
        losses = stack.observe(obs, actions, rewards, nxt, dones, self.mask(stack, rows))
        learning = stack.config.updates_per_slot > 0
        for n, i in zip(members, rows, strict=True):
            learned = learning and stack.replay.size[i] >= stack._learning_starts
            replies[n] = float(losses[i]) if learned else None

    def _greedy(self, stack, requests, members, replies) -> None:
        rows = [learner.index for learner, _, _ in requests]
        obs = np.zeros((stack.n_seeds, stack._offset.shape[0]))
        for i, (_, _, (o,)) in zip(rows, requests, strict=True):
            obs[i] = o
        actions = stack.greedy(obs, self.mask(stack, rows))
        for n, i in zip(members, rows, strict=True):
            replies[n] = int(actions[i])


__all__ = ["HubLearner", "LearnerHub", "stackable"]
