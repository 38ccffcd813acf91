"""Post-processing of the common result layout (any engine: native, YADE, LIGGGHTS).

Reads only DIR/{timeseries.csv, final.csv, meta.json, links.csv, snapshots/};
never imports an engine.  ``python -m postprocess --help`` lists the commands.
"""
