"""The registry of claims (``experiments/claims.toml``): what a confirmation run decides.

A result found while developing is a hypothesis. It becomes a claim once it is written
here, with its endpoint (metric, measured life or cumulative or a window, iteration), its
comparison (a minus b) and direction, and its family, and then confirmed on seeds that
did not choose it: the confirmation root, which no development run may use. Each family
declares its correction (Holm, with the Benjamini-Hochberg q beside it), its alpha, its
method (paired t or sign-flip, interval and p together) and its n, chosen by a power
calculation on the development variance (``python -m smca_experiments.claims_power``).
Every confirmation record carries the hash of its family's definition (the family, its
claims and the settings of their experiments, as the file declares them:
:func:`family_hash`), so records made under one definition of a family are never read
as if made under another, while an edit of one family leaves the records of the others
valid. ``confirmation.json`` records the registry file's git blob and commit beside.
"""

from __future__ import annotations

import functools
import hashlib
import re
import subprocess
from pathlib import Path
from typing import Any, ClassVar, Literal

from pydantic import ConfigDict, Field, field_validator, model_validator

from fungus_world.loading import LoadableConfig
from smca.core.errors import SmcaError
from smca.finite import FiniteModel

REGISTRY = Path(__file__).with_name("claims.toml")
"""The project's registry."""

EXPERIMENTS: tuple[str, ...] = ("ladder", "ladder-map", "paper-link", "paper-field")
LADDER_METRICS: tuple[str, ...] = ("life_expectancy", "efficiency", "resources_collected")
PAPER_METRICS: tuple[str, ...] = (
    "radio_energy_efficiency",
    "energy_efficiency",
    "delivery_ratio",
    "success_rate",
    "memory_bytes",
)


class SeedPlan(FiniteModel):
    """Which seeds development used and which are kept for confirmation."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    confirmation_root: int = Field(ge=0)
    """The root the confirmation seeds split from (``spawn_seeds(root, n)``)."""
    development_roots: list[int] = Field(min_length=1)
    """Roots development, pilots and tuning split their seeds from."""
    pilot_seeds: list[int] = Field(default_factory=list)
    """Seeds development used as they are, not split from a root."""
    checked_per_root: int = Field(500, ge=1, le=100_000)
    """How many seeds of each development root the disjointness check covers."""

    @model_validator(mode="after")
    def _confirmation_root_unused(self) -> SeedPlan:
        if self.confirmation_root in self.development_roots:
            raise ValueError("the confirmation root is also a development root")
        return self


class Family(FiniteModel):
    """Claims corrected together."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    description: str
    correction: Literal["holm"] = "holm"
    """The family-wise correction the verdicts use."""
    beside: Literal["bh"] = "bh"
    """Reported beside it: the Benjamini-Hochberg q-value."""
    alpha: float = Field(0.05, gt=0.0, lt=1.0)
    power: float = Field(0.8, gt=0.0, lt=1.0)
    """The power the n was chosen for."""
    n: int = Field(ge=2, le=10_000)
    """Paired seeds per claim: the first n seeds of the confirmation root."""
    method: Literal["t", "sign-flip"] = "t"
    """Interval and p together: the paired t-test, or the sign-flip permutation test."""
    power_basis: str = ""
    """Where the development variance behind n came from."""
    pending: str | None = None
    """Set while the family's experiment is still changing: its claims are declared but
    left out of the default run (``--only`` runs them); says why."""


class Claim(FiniteModel):
    """One registered claim: a minus b on one endpoint, in one direction."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: str
    statement: str
    """The claim in one sentence."""
    family: str
    experiment: Literal["ladder", "ladder-map", "paper-link", "paper-field"]
    condition: str = "default"
    """A ladder claim's world condition, by name in the ladder grid."""
    a: str
    """The mind or arm claimed better (or worse, with direction ``less``)."""
    b: str
    """The mind or arm it is compared with, on the same seeds."""
    metric: str
    scope: Literal["measured life", "cumulative", "window"] = "measured life"
    """A ladder claim measures one life; a paper claim sums iterations 1..``iteration``
    (cumulative) or ``window_start``..``iteration`` (window)."""
    iteration: int | None = Field(None, ge=1)
    window_start: int | None = Field(None, ge=1)
    direction: Literal["greater", "less"]
    """The sign of a - b the claim says."""
    development: dict[str, Any] = Field(default_factory=dict)
    """What the development runs showed (their n, mean difference, sd): the basis of the
    power calculation, and the hypothesis the claim came from."""

    @field_validator("id")
    @classmethod
    def _id(cls, value: str) -> str:
        if not re.fullmatch(r"[a-z0-9][a-z0-9_.-]{0,63}", value):
            raise ValueError("use 1-64 lower-case letters, digits, '.', '-' or '_'")
        return value

    @model_validator(mode="after")
    def _endpoint(self) -> Claim:
        if self.a == self.b:
            raise ValueError("a claim compares two different minds or arms")
        ladder = self.experiment in ("ladder", "ladder-map")
        metrics = LADDER_METRICS if ladder else PAPER_METRICS
        if self.metric not in metrics:
            raise ValueError(f"metric {self.metric!r}: use one of {', '.join(metrics)}")
        if ladder:
            if self.scope != "measured life" or self.iteration is not None:
                raise ValueError("a ladder claim's scope is the measured life, no iteration")
            if self.experiment == "ladder" and self.condition != "default":
                raise ValueError("a ladder claim is in the default world; use ladder-map")
            return self
        if self.scope == "measured life" or self.iteration is None:
            raise ValueError("a paper claim needs scope cumulative or window and an iteration")
        if self.scope == "window":
            if self.window_start is None or self.window_start > self.iteration:
                raise ValueError("a window needs window_start <= iteration")
        elif self.window_start is not None:
            raise ValueError("window_start is only for scope = 'window'")
        return self

    @property
    def scenario(self) -> str:
        return self.experiment.removeprefix("paper-")

    @property
    def first_iteration(self) -> int:
        """The first iteration (1-based) the endpoint sums."""
        return self.window_start if self.scope == "window" else 1

    def endpoint(self) -> str:
        if self.experiment in ("ladder", "ladder-map"):
            return f"{self.metric}, measured life, condition {self.condition}"
        span = f"iterations {self.first_iteration}-{self.iteration}"
        return f"{self.metric}, {self.scope} ({span})"


class ExperimentSettings(FiniteModel):
    """How the registry's experiments are run (the same for every claim of one)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    cycles: int = Field(500, ge=1)
    train_episodes: int = Field(10, ge=0)
    grid: str = "ladder_grid.toml"
    """The ladder grid the conditions are named in, relative to the registry's folder."""
    preset: Literal["paper", "tuned"] = "paper"
    config: str | None = None
    """A paper experiment TOML (relative to the registry's folder), else the defaults."""


class Registry(LoadableConfig, FiniteModel):
    """The whole registry."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    config_name: ClassVar[str] = "claims registry"

    seeds: SeedPlan
    experiments: dict[str, ExperimentSettings] = Field(default_factory=dict)
    families: dict[str, Family] = Field(min_length=1)
    claims: tuple[Claim, ...] = Field(min_length=1)

    @model_validator(mode="after")
    def _consistent(self) -> Registry:
        ids = [c.id for c in self.claims]
        if len(set(ids)) != len(ids):
            repeated = next(i for i in ids if ids.count(i) > 1)
            raise ValueError(f"claims: id {repeated!r} is declared twice")
        for claim in self.claims:
            if claim.family not in self.families:
                raise ValueError(f"claims.{claim.id}: no family {claim.family!r}")
        unknown = set(self.experiments) - set(EXPERIMENTS)
        if unknown:
            raise ValueError(f"experiments: unknown {sorted(unknown)[0]!r}")
        for name in self.families:
            if not any(c.family == name for c in self.claims):
                raise ValueError(f"families.{name}: no claim belongs to it")
        return self

    def settings(self, experiment: str) -> ExperimentSettings:
        return self.experiments.get(experiment, ExperimentSettings())

    def family_claims(self, family: str) -> list[Claim]:
        return [c for c in self.claims if c.family == family]

    def select(self, only: list[str] | None) -> list[Claim]:
        """The claims a run confirms: those named, else every claim of a family that is
        not pending."""
        if only is None:
            return [c for c in self.claims if self.families[c.family].pending is None]
        known = {c.id: c for c in self.claims}
        missing = [i for i in only if i not in known]
        if missing:
            raise ValueError(f"--only: no claim {missing[0]!r} in the registry")
        return [known[i] for i in dict.fromkeys(only)]


def load_registry(path: str | Path = REGISTRY) -> Registry:
    return Registry.from_file(path)


def family_definition(registry: Registry, name: str) -> dict[str, Any]:
    """What a family's confirmation records depend on, as the registry declares it: the
    family's settings (``pending`` aside: it says whether the default run selects the
    family, not what it claims), its claims in order, the settings of the experiments
    they name, and the confirmation root. Only values the file sets count (as a hash of
    the text would), so a new setting with a default elsewhere in the code leaves every
    family's hash as it was."""
    family = registry.families[name]
    claims = registry.family_claims(name)
    experiments = sorted({claim.experiment for claim in claims})
    return {
        "family": name,
        "definition": family.model_dump(mode="json", exclude_unset=True, exclude={"pending"}),
        "claims": [claim.model_dump(mode="json", exclude_unset=True) for claim in claims],
        "experiments": {
            experiment: (
                registry.experiments[experiment].model_dump(mode="json", exclude_unset=True)
                if experiment in registry.experiments
                else {}
            )
            for experiment in experiments
        },
        "confirmation_root": registry.seeds.confirmation_root,
    }


def family_hash(registry: Registry, name: str) -> str:
    """The SHA-1 of the family's definition in canonical JSON: what its records carry."""
    from smca_experiments.specs import canonical_json

    text = canonical_json(family_definition(registry, name))
    return hashlib.sha1(text.encode("utf-8")).hexdigest()


def family_hashes(registry: Registry) -> dict[str, str]:
    return {name: family_hash(registry, name) for name in registry.families}


def git_blob(data: bytes) -> str:
    """The hash git gives a file with these bytes (``git hash-object``)."""
    return hashlib.sha1(b"blob %d\0" % len(data) + data).hexdigest()


def registry_identity(path: str | Path) -> dict[str, Any]:
    """The registry file's blob hash and, where it lies in a git work tree, the last
    commit that changed it and whether the file as read is that committed version (only
    then were its claims declared before the run)."""
    from smca.files import read_bounded

    path = Path(path)
    blob = git_blob(read_bounded(path, "max_config_bytes", "claims registry"))
    identity: dict[str, Any] = {"path": str(path), "blob": blob, "commit": None, "committed": False}
    folder = path.resolve().parent
    try:
        commit = _git(folder, "log", "-1", "--format=%H", "--", path.resolve().name)
        head_blob = _git(folder, "rev-parse", f"HEAD:./{path.resolve().name}") if commit else ""
    except (OSError, subprocess.SubprocessError):
        return identity
    identity["commit"] = commit or None
    identity["committed"] = bool(commit) and head_blob == blob
    return identity


def _git(folder: Path, *args: str) -> str:
    done = subprocess.run(
        ["git", *args], cwd=folder, capture_output=True, text=True, timeout=60, check=False
    )
    return done.stdout.strip() if done.returncode == 0 else ""


@functools.cache
def reserved_root(path: str | Path = REGISTRY) -> int | None:
    """The project registry's confirmation root (None if the registry is not there)."""
    if not Path(path).is_file():
        return None
    return load_registry(path).seeds.confirmation_root


class ReservedSeedError(SmcaError, ValueError):
    """A development run asked for the seeds kept for confirmation."""


def check_development_root(root: int) -> None:
    """Refuse the confirmation root for anything but ``smca experiment confirm``."""
    if root == reserved_root():
        raise ReservedSeedError(
            f"root seed {root} is the confirmation root (experiments/claims.toml), reserved "
            "for smca experiment confirm: no development, pilot or tuning run may use it"
        )


def development_seeds(plan: SeedPlan) -> set[int]:
    """Every seed development may have used: the first ``checked_per_root`` of each
    development root, and the literal pilot seeds."""
    from smca_experiments.specs import spawn_seeds

    seeds = set(plan.pilot_seeds)
    for root in plan.development_roots:
        seeds.update(spawn_seeds(root, plan.checked_per_root))
    return seeds


def overlap(registry: Registry) -> set[int]:
    """Confirmation seeds that development could have used (empty: the plan holds)."""
    from smca_experiments.specs import spawn_seeds

    largest = max(family.n for family in registry.families.values())
    confirmation = set(spawn_seeds(registry.seeds.confirmation_root, largest))
    clash = confirmation & development_seeds(registry.seeds)
    roots = set(registry.seeds.development_roots) | set(registry.seeds.pilot_seeds)
    if registry.seeds.confirmation_root in roots:
        clash.add(registry.seeds.confirmation_root)
    return clash
