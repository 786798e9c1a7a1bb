"""Shared fixtures: puts ``training/`` on ``sys.path`` and limits torch to the machine's cores."""

import sys
from pathlib import Path

TRAINING = Path(__file__).resolve().parent.parent
if str(TRAINING) not in sys.path:
    sys.path.insert(0, str(TRAINING))

import torch  # noqa: E402

torch.set_num_threads(1)
