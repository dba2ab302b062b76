//! The model shapes the robot code is built for, listed once: a macro that runs a body
//! with the image side and group count of an artifact as constants, for every shape
//! the runtime's kernels are compiled at (sides 32, 64, 128; 3 or 6 groups).

/// Evaluates `$body` with `$s` (the image side) and `$g` (the groups) bound as `usize`
/// constants for the shape `($side, $groups)`, or `$other` for a shape not built in.
///
/// ```
/// let pixels = |side: u16, groups: u8| {
///     runtime_core::with_model_shape!(side, groups, |S, G| Some(S * S + 0 * G), None)
/// };
/// assert_eq!(pixels(64, 3), Some(4096));
/// assert_eq!(pixels(48, 3), None);
/// ```
#[macro_export]
macro_rules! with_model_shape {
    ($side:expr, $groups:expr, |$s:ident, $g:ident| $body:expr, $other:expr) => {
        match ($side, $groups) {
            (32, 3) => $crate::with_model_shape!(@bind 32, 3, $s, $g, $body),
            (32, 6) => $crate::with_model_shape!(@bind 32, 6, $s, $g, $body),
            (64, 3) => $crate::with_model_shape!(@bind 64, 3, $s, $g, $body),
            (64, 6) => $crate::with_model_shape!(@bind 64, 6, $s, $g, $body),
            (128, 3) => $crate::with_model_shape!(@bind 128, 3, $s, $g, $body),
            (128, 6) => $crate::with_model_shape!(@bind 128, 6, $s, $g, $body),
            _ => $other,
        }
    };
    (@bind $side:literal, $groups:literal, $s:ident, $g:ident, $body:expr) => {{
        #[allow(non_upper_case_globals, dead_code)]
        const $s: usize = $side;
        #[allow(non_upper_case_globals, dead_code)]
        const $g: usize = $groups;
        $body
    }};
}
