"""Procedurally generated performers and their 3D videos (test and tutorial data).

``data_synth.scenarios.handshake()`` and ``high_five()`` are the paper's two
experiments (docs/method.md §6); ``push``, ``punch`` and ``dap`` cover the other
commands of table 1.  Everything is seeded: same seed, same data.
"""

from data_synth import scenarios
from data_synth.capture import placement, record
from data_synth.motions import Motion
from data_synth.performer import Performer, make_performer

__all__ = ["Motion", "Performer", "make_performer", "placement", "record", "scenarios"]
