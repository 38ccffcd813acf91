import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))


def pytest_collection_modifyitems(config, items):
    """Under ``pytest -n 2 --dist loadgroup`` (the README's test command) the tests that share a
    module-scoped fixture (a pipeline run, a lab's samples, an ensemble) go to one worker, so the
    fixture is built once; every other test is handed out on its own."""
    for item in items:
        info = getattr(item, "_fixtureinfo", None)
        shared = [name for name in (info.names_closure if info else ())
                  if any(d.scope == "module" for d in info.name2fixturedefs.get(name) or ())]
        if shared:
            item.add_marker(pytest.mark.xdist_group(f"{item.path.stem}::{shared[0]}"))
