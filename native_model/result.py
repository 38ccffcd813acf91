"""What a run returns."""
from dataclasses import dataclass
from typing import Dict

import numpy as np


@dataclass
class RunResult:
    status: str                          # ok | unstable
    timeseries: Dict[str, np.ndarray]    # timeseries.csv's columns
    meta: dict                           # meta.json
    message: str = ""
