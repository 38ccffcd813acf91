"""Reading a result directory."""
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import pandas as pd


@dataclass
class Run:
    path: Path
    meta: dict
    timeseries: pd.DataFrame
    final: pd.DataFrame
    links: Optional[pd.DataFrame]
    snapshots: Optional[pd.DataFrame]     # index, t, stage, blade_x

    @property
    def has_blade(self):
        return "blade_fx" in self.timeseries.columns

    def snapshot(self, index):
        return pd.read_csv(self.path / "snapshots" / f"snap_{int(index):04d}.csv")

    def stage(self, kind):
        for st in self.meta.get("stages", []):
            if st["kind"] == kind:
                return st
        return None


def load_run(path):
    path = Path(path)
    meta = json.loads((path / "meta.json").read_text())
    ts = pd.read_csv(path / "timeseries.csv")
    final = pd.read_csv(path / "final.csv")
    links = pd.read_csv(path / "links.csv") if (path / "links.csv").exists() else None
    idx = path / "snapshots" / "index.csv"
    snaps = pd.read_csv(idx) if idx.exists() else None
    return Run(path, meta, ts, final, links, snaps)
