"""Design-of-experiments sweeps of RingTire (and QuarterCar): the spec (:mod:`.spec`), read and
checked before anything runs. The engine that runs a spec's runs (Dask) is not built yet."""

from .spec import Factor, Run, Spec, SpecError, load

__all__ = ["Factor", "Run", "Spec", "SpecError", "load"]
