"""Whether an engine can run a scene's options (standard library only: the adapters and the pipeline
use it; capabilities.json says what each engine has)."""
from .adapter_io import num


def option_problem(scene, caps):
    """Why the engine with capabilities ``caps`` cannot run the scene's options (None if it can):
    what its slider caps (only matters when some contact has a tangential dashpot), the moment arm
    of the tangential force (when some contact has a tangential spring) and Cundall's local damping."""
    pairs = scene["contact_pairs"] + scene["wall_pairs"]
    arm = scene.get("tangential", {}).get("arm", "radius")
    if arm not in caps["arm"] and any(num(p["ks"]) > 0 for p in pairs):
        return (f"tangential.arm is {arm}, and this engine's tangential force acts at "
                f"{' or '.join(caps['arm'])} (set tangential: {{arm: contact_point}})")
    limits = scene.get("tangential", {}).get("slider_limits", "spring_and_dashpot")
    if limits not in caps["slider_limits"] and any(
            num(p["eta_s"]) > 0 for p in pairs):
        return (f"tangential.slider_limits is {limits} with tangential dashpots, and this engine's slider "
                f"caps only {' or '.join(caps['slider_limits'])} (set tangential: {{slider_limits: spring}})")
    if scene.get("integrator", {}).get("local_damping", 0.0) > 0 and not caps["local_damping"]:
        return "integrator.local_damping > 0, and this engine has no local (Cundall) damping"
    return None
