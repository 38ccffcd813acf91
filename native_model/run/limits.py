"""What a run may ask for, and the stages a scene runs."""
from ..errors import SceneError
from .blade import cutting_duration


def stages_of(scene):
    """The scene's stages; a scene without stages is one stage of time.duration."""
    if scene.stages:
        return scene.stages
    return [{"kind": "run", "duration": scene.duration, "output_every": scene.output_every,
             **({"snapshot_every": scene.snapshot_every} if scene.snapshot_every else {})}]


MAX_STEPS = 1.0e10
MAX_ELEMENT_STEPS = 1.0e13      # about a week at this engine's 2e7 element-steps/s a thread
MAX_ROWS = 1.0e7                # rows of timeseries.csv (kept in memory too)


def check_budget(sim):
    """Refuse a run whose step or row count no machine here finishes (dt: 1e-300, duration: 1e300)."""
    dt, n = sim.dt, sim.scene.n_particles
    steps = rows = 0.0
    for st in stages_of(sim.scene):
        if st["kind"] == "form_links":
            continue
        d = cutting_duration(sim) if st["duration"] == "auto" else st["duration"]
        k = d / dt
        steps += k
        rows += k / max(1.0, round(st["output_every"] / dt))
    key = "stages" if sim.scene.stages else "time"
    if not (steps <= MAX_STEPS and steps * n <= MAX_ELEMENT_STEPS):
        raise SceneError(sim.scene.source, key, f"the run would take {steps:.3g} steps of {dt:.3g} s "
                         f"({steps * n:.3g} element-steps)",
                         f"the limit is {MAX_STEPS:.0e} steps and {MAX_ELEMENT_STEPS:.0e} element-steps: "
                         "shorten the run or raise dt")
    if not rows <= MAX_ROWS:
        raise SceneError(sim.scene.source, "output.every" if key == "time" else "stages",
                         f"the run would write {rows:.3g} rows", f"write at most {MAX_ROWS:.0e}: raise output_every")
