//! `RingTire.so`: the FMI 2.0 Co-Simulation C API of the RingTire model. Everything lives in the
//! `ringtire-fmu` crate (the model) and the `fmi2-cs` layer (the ABI); this crate only emits the
//! `fmi2*` symbols, once, for this binary.

fmi2_cs::export_fmi2!(ringtire_fmu::RingTire);
