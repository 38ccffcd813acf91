"""Benchmarks and stability probes that drive the engine (native_model) from outside it.

    python -m benchmarks bench      # native (1, 2 threads), YADE and LIGGGHTS on the same scenes
    python -m benchmarks.ceiling SCENE.yaml   # the native step against a bare linear kernel

``bench``: element-steps/s and ratios within one run (bench.py); ``ceiling``: how close the
native step is to the machine's limit (ceiling.py); ``probes``: one-contact scenes whose observed
blow-up threshold the stability study and tests hold against the predicted bound (probes.py).
"""
