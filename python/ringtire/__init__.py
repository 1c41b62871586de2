"""RingTire's Python side: co-simulation masters for RingTire.fmu and QuarterCar.fmu
(:mod:`ringtire.cosim`), the metrics of a run (:mod:`ringtire.metrics`) and design-of-experiments
sweeps on Dask (:mod:`ringtire.sweep`, the command ``ringtire-sweep``).

The package lives in the repository's ``python/`` folder and is installed into ``.venv`` in
editable mode by ``scripts/setup-env.sh`` (``need_venv``), so ``import ringtire`` reads these
files themselves; the FMUs and the ``ringtire`` command line it drives are built by
``./scripts/build-fmu`` and ``cargo build --release -p ringtire-cli``.
"""
