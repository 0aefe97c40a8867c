"""The agriculture field: a plantation worked by task robots that coordinate over the radio.

``run_field(FieldConfig(), "madqrl", "learning", seed=0, iterations=3).summary()`` runs it.
"""

from fungus_world.field.config import (
    DEFAULT_EDGES,
    DEFAULT_FIELD_RADIO,
    DEFAULT_TASKS,
    FieldConfig,
    TaskSpec,
    duration_slots,
)
from fungus_world.field.metrics import FieldMetrics
from fungus_world.field.minds import (
    MIND_LEVELS,
    Recharge,
    SeekTask,
    WorkCell,
    field_mind,
    field_reactive_agents,
)
from fungus_world.field.runner import SUMMARY_KEYS, FieldResult, field_summary, run_field
from fungus_world.field.terrain import KIND_NAMES, FieldMap, build_map, smooth_field
from fungus_world.field.world import LEGEND, FieldStep, FieldWorld, Message

__all__ = [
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
    "smooth_field",
]
