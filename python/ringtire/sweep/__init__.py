"""Design-of-experiments sweeps of RingTire and QuarterCar: the spec, read and checked before
anything runs (:mod:`.spec`), the engine that runs its runs on Dask and keeps the results as
Parquet (:mod:`.engine`), and the command ``ringtire-sweep`` (:mod:`.cli`)."""

from .spec import Factor, Run, Spec, SpecError, load

__all__ = ["Factor", "Run", "Spec", "SpecError", "load"]
