"""Why the field's receivers reposition, and what their steps buy: measured, per decision.

Runs one learner arm of the experiment's field (the paper preset, ``PAPER_FIELD``) on
development seeds for ``iterations`` iterations and, over the last ``window`` of them,
records every decision of every receiver's mobility learner (robot B of a link): whether
it stepped, the SINR it read before and after the slot, the mean-channel SINR of its
incoming link before and after (path loss, foliage, shadowing, the co-channel senders at
the levels they sent at), the step's own effect (the mean-channel SINR at the new spot
less at the old one, everything else as it was in the slot: what the step changed for
good), how its sender's power level changed, the rate the link delivered, and, for
MADQRL and the tables, the learner's Q-value gap between the step it took and staying
(and whether the step had a value of exactly 0, untried, while staying's was below 0).
Summaries by what the receiver did, and the stepping receivers' share
of the arm's radio energy.

    python -m smca_experiments.field_diagnosis OUT [--arm madqrl] [--root 2] [--seeds 3]
        [--iterations 30] [--window 10]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np
from smca_experiments.field_headroom import field_config
from smca_experiments.report import atomic_write_text, write_json
from smca_experiments.specs import spawn_seeds


def _mean_sinr_db(world, link: int, receiver_xy: np.ndarray | None = None) -> float:
    """The link's SINR on its mean channel with the co-channel senders at their levels
    (the receiver's antenna at ``receiver_xy`` if given)."""
    from fungus_world.radio.units import dbm_to_mw, mw_to_dbm

    radio = world.config.radio
    levels = world.last_levels
    sender, receiver = int(world.link_sender[link]), int(world.link_receiver[link])
    antennas = world.antenna_xy()
    if receiver_xy is not None:
        antennas[receiver] = receiver_xy
    level = max(int(levels[sender]), 1)
    signal = float(radio.tx_power_dbm(level)) - float(
        world.channel.large_scale_loss_db(antennas[sender], antennas[receiver])
    )
    others = world.link_sender[np.flatnonzero(world.co_channel[link])]
    on = others[levels[others] > 0]
    interference = 0.0
    if len(on):
        loss = world.channel.large_scale_loss_db(antennas[on], antennas[receiver][None, :])
        interference = float(dbm_to_mw(radio.tx_power_dbm(levels[on]) - loss).sum())
    floor = mw_to_dbm(interference + float(dbm_to_mw(radio.noise_floor_dbm)))
    return signal + 2.0 * radio.antenna_gain_dbi - float(floor)


def diagnose(arm: str, seed: int, iterations: int, window: int) -> dict[str, Any]:
    from fungus_world.field import FieldWorld, field_mind
    from fungus_world.field.runner import field_arm
    from smca.learning.radio_agents import ReceiverMobilityLearner

    cfg = field_config({})
    level, chooser = field_arm(arm, cfg.minds.deliberative)
    world_seq, minds_seq = np.random.SeedSequence(seed).spawn(2)
    world = FieldWorld(cfg, seed=int(world_seq.generate_state(1)[0]))
    minds = [
        field_mind(level, chooser, s, minds=cfg.resolved_minds, power_levels=cfg.power_levels)
        for s in minds_seq.spawn(world.n_robots)
    ]
    movers = {
        i: next(a for a in m.agents() if isinstance(a, ReceiverMobilityLearner))
        for i, m in enumerate(minds)
        if any(isinstance(a, ReceiverMobilityLearner) for a in m.agents())
    }
    incoming = {int(r): i for i, r in reversed(list(enumerate(world.link_receiver)))}
    rows: list[dict[str, Any]] = []
    energy = {"transmit": 0.0, "moves": 0.0}
    for it in range(iterations):
        percepts = world.reset()
        for mind in minds:
            mind.reset()
        measured = it >= iterations - window
        for _ in range(cfg.slots):
            actions = [m.decide(p) for m, p in zip(minds, percepts, strict=True)]
            before = (
                {r: _mean_sinr_db(world, incoming[r]) for r in movers if r in incoming}
                if measured
                else {}
            )
            spots, levels = world.antenna_xy(), world.last_levels
            step = world.step(actions)
            if measured:
                for r, agent in movers.items():
                    if r not in incoming or not percepts[r].extras.get("incoming"):
                        continue
                    chosen = actions[r].reposition
                    obs = agent.observation(percepts[r], None)
                    gap = untried = None
                    q_values = getattr(agent.learner, "q_values", None)
                    if q_values is not None and chosen:
                        q = np.asarray(q_values(obs), dtype=float)
                        gap = float(q[int(chosen)] - q[0])
                        untried = bool(q[int(chosen)] == 0.0 and q[0] < 0.0)
                    after = step.percepts[r]
                    sender = int(world.link_sender[incoming[r]])
                    here = _mean_sinr_db(world, incoming[r])
                    rows.append(
                        {
                            "chose_step": bool(chosen),
                            "stepped": bool(step.repositioned[r]),
                            "task_move": bool(step.moved[r]),
                            "sinr_before_db": float(obs[1]),
                            "sinr_after_db": float(after.extras["reception"].sinr_db),
                            "mean_sinr_change_db": here - before[r],
                            "step_effect_db": here - _mean_sinr_db(world, incoming[r], spots[r]),
                            "sender_level_change": int(world.last_levels[sender] - levels[sender]),
                            "q_gap": gap,
                            "step_untried": untried,
                            "rate_after_mbps": float(
                                step.percepts[int(world.link_sender[incoming[r]])].extras.get(
                                    "delivered_rate_mbps"
                                )
                                or 0.0
                            ),
                        }
                    )
            percepts = step.percepts
        for mind in minds:
            mind.end(died=False)
        if measured:
            m = world.metrics
            energy["transmit"] += m.transmit_energy_j
            energy["moves"] += m.reposition_energy_j
    return {"arm": arm, "seed": seed, "rows": rows, "energy_window": energy}


def summarise(runs: list[dict[str, Any]]) -> dict[str, Any]:
    rows = [r for run in runs for r in run["rows"]]
    stepped = [r for r in rows if r["stepped"]]
    stayed = [r for r in rows if not r["chose_step"] and not r["task_move"]]

    def mean(values: list[float]) -> float:
        return float(np.mean(values)) if values else float("nan")

    def part(group: list[dict[str, Any]]) -> dict[str, Any]:
        change = [r["sinr_after_db"] - r["sinr_before_db"] for r in group]
        return {
            "decisions": len(group),
            "sinr_before_db": mean([r["sinr_before_db"] for r in group]),
            "reading_change_db": mean(change),
            "mean_channel_change_db": mean([r["mean_sinr_change_db"] for r in group]),
            "share_mean_channel_better": mean([r["mean_sinr_change_db"] > 0 for r in group]),
            "rate_after_mbps": mean([r["rate_after_mbps"] for r in group]),
            "step_effect_db": mean([r["step_effect_db"] for r in group]),
            "share_step_effect_above_1db": mean([r["step_effect_db"] > 1.0 for r in group]),
            "sender_level_change": mean([r["sender_level_change"] for r in group]),
            "sender_level_rose": mean([r["sender_level_change"] > 0 for r in group]),
        }

    gaps = [r["q_gap"] for r in stepped if r["q_gap"] is not None]
    untried = [r["step_untried"] for r in stepped if r.get("step_untried") is not None]
    moves = sum(run["energy_window"]["moves"] for run in runs)
    transmit = sum(run["energy_window"]["transmit"] for run in runs)
    return {
        "move_share_of_radio_energy": moves / (moves + transmit) if moves + transmit else 0.0,
        "receiver_decisions": len(rows),
        "step_share": len(stepped) / len(rows) if rows else float("nan"),
        "stepped": part(stepped),
        "stayed": part(stayed),
        "low_sinr_stepped": part([r for r in stepped if r["sinr_before_db"] < 0]),
        "low_sinr_stayed": part([r for r in stayed if r["sinr_before_db"] < 0]),
        "q_gap_of_steps": {
            "mean": mean(gaps),
            "median": float(np.median(gaps)) if gaps else float("nan"),
            "share_below_0.1": mean([g < 0.1 for g in gaps]),
            "share_untried_over_negative_stay": mean(untried),
        },
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--arm", default="madqrl")
    parser.add_argument("--root", type=int, default=2)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--iterations", type=int, default=30)
    parser.add_argument("--window", type=int, default=10)
    args = parser.parse_args(argv)
    if args.root == 20261223:
        parser.error("root 20261223 is kept for confirmation")
    args.out.mkdir(parents=True, exist_ok=True)
    runs = [
        diagnose(args.arm, seed, args.iterations, args.window)
        for seed in spawn_seeds(args.root, args.seeds)
    ]
    lines = "\n".join(json.dumps(r) for run in runs for r in run["rows"]) + "\n"
    atomic_write_text(args.out / f"decisions_{args.arm}.jsonl", lines)
    summary = {
        "arm": args.arm,
        "root": args.root,
        "seeds": args.seeds,
        "iterations": args.iterations,
        "window": args.window,
        "summary": summarise(runs),
    }
    write_json(args.out / f"diagnosis_{args.arm}.json", summary)
    print(json.dumps(summary["summary"], indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
