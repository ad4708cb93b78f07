"""The paper's reference figures (Yu, Yang et al., Nature Machine Intelligence 2023), as data.

The numbers live in `paper_reference.yaml` beside this file, each with where in the paper it comes from; the key
states per skill are the tasks' own (`a1_core.tasks.TASKS[...].key_states`, the one definition that layouts and
the comparison share).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from a1_core.tasks import TASKS

PAPER: dict[str, Any] = yaml.safe_load((Path(__file__).with_name("paper_reference.yaml")).read_text())
# the key states the paper found for the skills it analysed (pacing and galloping use bounding's, as it says)
PAPER_KEY_STATES: dict[str, list[str]] = {task: list(TASKS[task].key_states) for task in ("recovery", "trot", "bound")}
