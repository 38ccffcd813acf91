"""The rules every engine applies alike, independent of any one scene: where the blade starts and
how long it cuts (``placement``), whether a scene's tension links are bonds (``bonds``), whether an
engine can run a scene's options (``options``), and the adapters' number format and one-line
refusal (``adapter_io``).

Standard library only: YADE's script imports it under Debian's system Python.  How each engine
finds it (docs/architecture.md): the project's Python has it installed (pyproject.toml, the set-up's
``pip install -e .``): the native engine, the LIGGGHTS adapter and the pipeline import it as any
package; the YADE script, run by ``yade`` outside that environment, puts the project's root on its
path in its first lines (yade_scripts/run_scene.py), the one place a path is set.
"""
