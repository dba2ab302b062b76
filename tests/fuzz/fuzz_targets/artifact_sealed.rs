#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_checks::artifact_sealed(data));
