"""Which engine can run which scene: the capability check the adapters also apply."""
from engine_rules.bonds import bond_problem
from engine_rules.options import option_problem


def can_run(engine, scene, resolved, caps):
    """(True, "") or (False, why) for a validated scene (native_model.Scene); ``resolved()`` gives the
    resolved scene the adapters read (asked only when needed: it builds the state), ``caps`` the
    engine's capabilities.json.  The native engine runs everything."""
    if engine == "native":
        return True, ""
    if getattr(scene, "dimensions", 2) not in caps.get("dimensions", [2]):
        return False, f"a {scene.dimensions}D scene"
    if getattr(scene, "dimensions", 2) == 3 and scene.stages:
        return False, "a staged 3D scene (the adapter runs a 3D scene as one stage)"
    missing = [law for law in scene.laws if law not in caps["laws"]]
    bond = [law for law in missing if law in caps.get("bond_laws", ())]
    if bond and bond == missing:
        why = bond_problem(resolved())
        if why is not None:
            return False, f"uses {', '.join(bond)}, and {why}"
        missing = []
    if missing:
        return False, f"uses {', '.join(missing)}"
    if scene.mass_model not in caps["mass_models"]:
        return False, f"mass model {scene.mass_model}"
    if scene.stages and not caps["stages"]:
        return False, "staged scene"
    if getattr(scene, "dimensions", 2) == 3:
        moving = (scene.fixed & ((scene.vel != 0).any(axis=1) | (scene.omega != 0).any(axis=1))).any()
    else:
        moving = any(f and (vx or vy or w) for f, vx, vy, w in zip(scene.fixed, scene.vx, scene.vy, scene.omega))
    if not caps["moving_fixed_elements"] and moving:
        return False, "fixed elements with a prescribed velocity"
    why = option_problem(resolved(), caps)
    if why:
        return False, why
    return True, ""
