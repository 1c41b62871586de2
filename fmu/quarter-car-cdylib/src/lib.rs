//! `QuarterCar.so`: the FMI 2.0 Co-Simulation C API of the QuarterCar model (model code in the
//! `quarter-car-fmu` crate, the ABI in the shared `fmi2-cs` layer).

fmi2_cs::export_fmi2!(quarter_car_fmu::QuarterCarModel);
