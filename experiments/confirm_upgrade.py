"""Give confirmation records made under a whole-registry hash their family's hash.

Records made before the reuse check went per family carry the git blob of the whole
registry file they were made under (``config.registry``), so an edit of any family
refused them all. ``python -m smca_experiments.confirm_upgrade OUT --made-under FILE``
reads FILE, the registry those records were made under (its blob must be theirs: e.g.
``git show COMMIT:experiments/claims.toml > FILE``), finds for each record the family
of the claims that need it (its experiment, condition or iteration, its mind or arm, and
its seed among the family's first n confirmation seeds), and writes the record again with
that family's name and its hash under FILE in place of the blob. The results are not
touched; the run keys follow the new configs; a report's families gain their hash under
FILE. Whether the records are then reused is for ``smca experiment confirm`` to decide:
only where a family's definition now is the one its records were made under.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from smca_experiments.claims import Claim, Registry, family_hashes, git_blob
from smca_experiments.confirm import RUNS, RegistryMismatchError
from smca_experiments.specs import RunSpec, spawn_seeds


def _needs(claim: Claim, config: dict[str, Any]) -> bool:
    """Whether a run with this config is one of the claim's two sides."""
    if claim.experiment in ("ladder", "ladder-map"):
        return (
            config.get("experiment") == "ladder"
            and config.get("condition", "default") == claim.condition
            and config.get("mind") in (claim.a, claim.b)
        )
    return (
        config.get("experiment") == claim.experiment
        and config.get("arm") in (claim.a, claim.b)
        and config.get("iterations") == claim.iteration
    )


def family_of(record: dict[str, Any], registry: Registry) -> str:
    """The one family whose claims need this run."""
    config, seed = record["config"], int(record["seed"])
    root = registry.seeds.confirmation_root
    names = {
        claim.family
        for claim in registry.claims
        if _needs(claim, config) and seed in spawn_seeds(root, registry.families[claim.family].n)
    }
    if len(names) != 1:
        found = ", ".join(sorted(names)) or "none"
        raise RegistryMismatchError(
            f"record {record['key'][:12]} is needed by the claims of {found} families of the "
            "registry it was made under, not of one; it cannot be given one family's hash"
        )
    return names.pop()


def upgrade(out: Path, made_under: Path) -> dict[str, int]:
    """Rewrite ``out``'s records made under ``made_under`` (see the module docstring);
    returns how many records each family got. Records that already carry a family hash
    are kept as they are."""
    from smca_experiments.lock import folder_lock
    from smca_experiments.records import load_records
    from smca_experiments.report import write_json

    from smca.files import atomic_write_text, read_bounded

    data = read_bounded(made_under, "max_config_bytes", "claims registry")
    blob = git_blob(data)
    registry = Registry.from_file(made_under)
    hashes = family_hashes(registry)
    counts: dict[str, int] = {}
    with folder_lock(out):
        records = load_records(out / RUNS)
        lines = []
        for record in records.values():
            config = dict(record["config"])
            if "family_hash" not in config:
                if config.get("registry") != blob:
                    raise RegistryMismatchError(
                        f"{out / RUNS}: record {record['key'][:12]} was made under registry blob "
                        f"{str(config.get('registry'))[:12]}, not {made_under}'s {blob[:12]}"
                    )
                name = family_of(record, registry)
                del config["registry"]
                config.update(family=name, family_hash=hashes[name])
                counts[name] = counts.get(name, 0) + 1
            spec = RunSpec(record["experiment"], config, record["seed"])
            record = {**record, "key": spec.key, "config": spec.config}
            lines.append(json.dumps(record, ensure_ascii=False, allow_nan=False))
        if counts:
            atomic_write_text(out / RUNS, "".join(line + "\n" for line in lines))
        report = out / "confirmation.json"
        if counts and report.is_file():
            summary = json.loads(read_bounded(report, "max_config_bytes", "report"))
            if summary.get("registry", {}).get("blob") == blob:
                for name, family in summary.get("families", {}).items():
                    if name in hashes:
                        family["hash"] = hashes[name]
                write_json(report, summary)
    return counts


def main(argv: list[str] | None = None) -> dict[str, int]:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=Path, help="the confirmation folder")
    parser.add_argument(
        "--made-under", type=Path, required=True, help="the registry the records were made under"
    )
    args = parser.parse_args(argv)
    counts = upgrade(args.out, args.made_under)
    print({"records given their family's hash": counts})
    return counts


if __name__ == "__main__":
    main()
