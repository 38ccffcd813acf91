"""A run of a scene: its stages (``stages``) and what they do between the step loop's calls.

* ``stages``: the stage sequence (consolidation, form_links, settle, cutting) and the result layout;
* ``record``: each row checked, kept, written, snapshotted; progress lines;
* ``blade``: the blade placed on the consolidated surface, moved, its force per row;
* ``links``: links at t = 0 and at form_links, and what the cut did to them;
* ``boundaries``: container sides taken out, the floor fixed;
* ``limits``: what a run may ask for;
* ``saved_state``: the state before the cut, saved and resumed.

The functions take a :class:`~native_model.simulation.Simulation` and change its state between
kernel calls; none of them is jitted.
"""
from .boundaries import remove_walls
from .links import form_links, link_element_pairs, link_material_pairs
from .saved_state import consolidation_key, signature
from .stages import run_stages

__all__ = ["run_stages", "form_links", "link_element_pairs", "link_material_pairs", "remove_walls", "signature",
           "consolidation_key"]
