#![no_main]

static HOOK: std::sync::Once = std::sync::Once::new();

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    HOOK.call_once(|| {
        // libFuzzer's hook aborts on every panic, also one that is caught. The XML
        // layer's known panic (RustyXML on an unbound namespace prefix, REPORT.md) is
        // caught by `SerialChain::from_urdf_str` and refused as `ChainError::Malformed`
        // (which `fuzz_checks::urdf_chain` accepts); every other panic still aborts.
        let abort = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if info.location().is_some_and(|l| l.file().contains("RustyXML")) {
                return;
            }
            abort(info);
        }));
    });
    fuzz_checks::urdf_chain(data)
});
