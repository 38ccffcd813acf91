"""Run a resolved scene in LIGGGHTS 3.8 (Debian package ``liggghts``) and write the common layout.

    python -m liggghts_scripts run SCENE.json --out DIR

Standard library only.  The input file, STL meshes and the LIGGGHTS log stay in DIR/liggghts/.
"""
