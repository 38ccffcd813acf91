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

    @property
    def dimensions(self):
        return int(self.meta.get("dimensions", 2))

    def side_view(self, frame=None):
        """The elements (final.csv, or ``frame``) in the plane of the cut: x and the height as x, y
        (a 3D run's z is its height; 2D frames as they are)."""
        df = self.final if frame is None else frame
        return df.assign(y=df["z"]) if self.dimensions == 3 else df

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
