"""The agriculture field: a plantation worked by task robots that coordinate over the radio.

``run_field(FieldConfig(), "madqrl", seed=0, iterations=3).summary()`` runs one arm.
"""

from fungus_world.field.config import (
    DEFAULT_EDGES,
    DEFAULT_FIELD_RADIO,
    DEFAULT_TASKS,
    FIELD_PRESETS,
    FieldConfig,
    TaskSpec,
    duration_slots,
)
from fungus_world.field.deliberative import BDIRecharge, BDIWork, field_deliberative_agents
from fungus_world.field.metrics import FieldMetrics
from fungus_world.field.mindconfig import FIELD_LEARNING, FieldBDISettings, FieldMinds
from fungus_world.field.minds import (
    MIND_LEVELS,
    Recharge,
    SeekTask,
    WorkCell,
    field_mind,
    field_reactive_agents,
)
from fungus_world.field.runner import (
    FIELD_ARMS,
    SUMMARY_KEYS,
    FieldResult,
    field_arm,
    field_summary,
    learner_record,
    run_field,
    run_field_seeds,
)
from fungus_world.field.terrain import KIND_NAMES, FieldMap, build_map, smooth_field
from fungus_world.field.world import LEGEND, FieldStep, FieldWorld, Message

__all__ = [
    "FIELD_ARMS",
    "FIELD_LEARNING",
    "FIELD_PRESETS",
    "BDIRecharge",
    "BDIWork",
    "FieldBDISettings",
    "FieldMinds",
    "field_arm",
    "field_deliberative_agents",
    "learner_record",
    "DEFAULT_EDGES",
    "DEFAULT_FIELD_RADIO",
    "DEFAULT_TASKS",
    "KIND_NAMES",
    "LEGEND",
    "MIND_LEVELS",
    "SUMMARY_KEYS",
    "FieldConfig",
    "FieldMap",
    "FieldMetrics",
    "FieldResult",
    "FieldStep",
    "FieldWorld",
    "Message",
    "Recharge",
    "SeekTask",
    "TaskSpec",
    "WorkCell",
    "build_map",
    "duration_slots",
    "field_mind",
    "field_summary",
    "field_reactive_agents",
    "run_field",
    "run_field_seeds",
    "smooth_field",
]
