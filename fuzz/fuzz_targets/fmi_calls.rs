//! libFuzzer target: the input is a program of FMI 2.0 calls on up to three RingTire instances
//! (see `ringtire_robustness::fuzz`); a broken promise of the FMU panics and is reported.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    ringtire_robustness::fuzz::run(data);
});
