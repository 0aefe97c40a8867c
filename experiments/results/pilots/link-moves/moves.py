"""Why B keeps moving on some seeds of the link's default run: its choices in the last
window (iterations 76-100) of one MADQRL run of the paper preset.

    python experiments/results/pilots/link-moves/moves.py SEED   # one JSON line

Per run: B's executed moves an iteration; of B's decisions, how many chose a move and
how many of those were greedy (epsilon is at its floor); the gap between the Q-value of
B's best move and that of staying (in B's reward unit, 20 dB); the SINR change over the
3 slots after an executed move against the 3 before; how often the next move undoes the
last; the mean A-B distance at the first and last slot.
"""

from __future__ import annotations

import json
import sys

import numpy as np
import torch

from fungus_world.link import LinkConfig, LinkScenario

WINDOW_START = 75  # 0-based: iteration 76


def diagnose(seed: int, iterations: int = 100) -> dict:
    torch.set_num_threads(1)
    scenario = LinkScenario(LinkConfig(), "madqrl", seed)
    learner = scenario.learner_b
    log: list[tuple[int, int, float, float, float]] = []
    act = learner.act

    def logged_act(observation):
        if len(scenario._records) < WINDOW_START:
            return act(observation)
        q = learner.q_values(observation)
        epsilon = learner.current_epsilon
        action = act(observation)
        log.append((action, int(q.argmax()), float(q[0]), float(np.max(q[1:])), epsilon))
        return action

    learner.act = logged_act
    for _ in range(iterations):
        scenario.run_iteration()
    result = scenario.result()
    move, sinr = result.move[WINDOW_START:], result.sinr_db[WINDOW_START:]
    choices = np.array(log)
    chose_move = choices[:, 0] > 0
    gap = choices[:, 3] - choices[:, 2]
    changes = [
        sinr[i, s : s + 3].mean() - sinr[i, s - 3 : s].mean()
        for i in range(move.shape[0])
        for s in np.flatnonzero(move[i] > 0)
        if 3 <= s < move.shape[1] - 3
    ]
    undone = pairs = 0
    for row in move:
        done = row[row > 0]
        for x, y in zip(done[:-1], done[1:], strict=True):
            pairs += 1
            undone += int((x - 1 + 4) % 8 == y - 1)
    distance = result.distance_m[WINDOW_START:]
    return {
        "seed": seed,
        "executed_moves_per_iteration": float((move > 0).sum(1).mean()),
        "decisions": len(choices),
        "epsilon_last": float(choices[-1, 4]),
        "moves_chosen": int(chose_move.sum()),
        "moves_chosen_greedy_share": float((choices[:, 0] == choices[:, 1])[chose_move].mean()),
        "best_move_minus_stay_q_mean": float(gap.mean()),
        "best_move_minus_stay_q_sd": float(gap.std()),
        "sinr_change_after_move_db": float(np.mean(changes)),
        "sinr_change_after_move_sd_db": float(np.std(changes)),
        "next_move_undoes_share": undone / pairs if pairs else None,
        "window_sinr_mean_db": float(sinr.mean()),
        "distance_first_last_slot_m": [float(distance[:, 0].mean()), float(distance[:, -1].mean())],
    }


if __name__ == "__main__":
    print(json.dumps(diagnose(int(sys.argv[1]))))
