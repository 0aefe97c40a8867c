"""MADQRL: the mobility-aware deep Q-learner of the paper (Algorithm 1, eq. 9).

One module per job: :mod:`.config` (the settings a preset fills and one robot's learner
config), :mod:`.network` (the CNN), :mod:`.learner` (acting, the state sequence, the
replay, C updates a slot), :mod:`.backends` (the three update backends, one entry point
each) and :mod:`.checkpoint` (saving and bounded, checked loading).

Defaults the paper leaves open come from the GZHU-DVL code of the same group
(``reference/radio_dqn_notes.md`` 1.2-1.4): beta 0.6, SGD with momentum 0.9 and weight
decay 5e-7, epsilon 0.9 -> 0.1. Updates evaluate the CNN as plain matrix products with the
gradient written out (:mod:`smca.learning.matmul_q`, ``network_compute="matmul"``), about
twice as fast on a CPU as the nn modules with autograd (``"modules"``), which remain the
reference: the same parameters, function and gradient to float rounding.
"""

from smca.learning.madqrl.checkpoint import CHECKPOINT_FORMAT
from smca.learning.madqrl.config import MADQRLConfig, MADQRLSettings, check_run_memory
from smca.learning.madqrl.learner import MADQRLLearner
from smca.learning.madqrl.network import q_network

__all__ = [
    "CHECKPOINT_FORMAT",
    "MADQRLConfig",
    "MADQRLLearner",
    "MADQRLSettings",
    "check_run_memory",
    "q_network",
]
