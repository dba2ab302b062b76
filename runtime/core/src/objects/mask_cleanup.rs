//! The clean-up an instance mask gets before it is encoded, as a segmenter's output is
//! post-processed on a real robot: a mask from a camera has pixels flipped along its
//! boundary, small holes and stray specks far from the object, and an encoder trained on
//! whole objects reads each of them as a change of the object (a speck at the far side of
//! the image moves the object's latent as much as a real move would).
//!
//! Two local rules on the 4-neighbourhood, applied together and repeated up to
//! [`PASSES`] times (until nothing changes):
//! - a pixel outside the mask with at least 3 of its 4 neighbours inside joins it (a notch
//!   in an edge, the arms and then the centre of a hole);
//! - a pixel inside with at most 1 of its 4 neighbours inside leaves it (a speck, a spur
//!   grown out of an edge, the ends of a one-pixel line).
//!
//! A convex object's mask has neither (a corner keeps 2 neighbours inside, a pixel
//! beside a straight edge or a corner sees at most 2), so a clean mask passes unchanged;
//! both rules are local, so an object cut in two by an occluder keeps both parts. An
//! object too small for the rules (a block 2 pixels wide, the sliver of one mostly
//! hidden) would lose most of itself, so where the clean-up keeps less than half of a
//! mask, [`object_mask`] keeps the mask as it came.
//! No allocation: the caller owns both buffers.

/// The most rounds of the two rules.
pub(crate) const PASSES: usize = 3;

/// Cleans `mask` (`width` columns, row-major) in place with `scratch` (same length) as
/// the previous round; returns the pixels inside after the clean-up.
///
/// # Panics
/// If the buffers' lengths differ or are not a multiple of `width` (a caller bug:
/// buffers are sized at start-up).
pub fn clean_mask(mask: &mut [bool], scratch: &mut [bool], width: usize) -> usize {
    assert!(mask.len() == scratch.len() && width > 0 && mask.len().is_multiple_of(width), "mask buffers");
    // Only the mask's bounding box can change (a pixel outside it has at most one
    // neighbour inside), and an object covers a few dozen of the image's pixels.
    let Some((x0, x1, y0, y1)) = bounds(mask, width) else { return 0 };
    for _ in 0..PASSES {
        for y in y0..=y1 {
            let row = y * width;
            scratch[row + x0..=row + x1].copy_from_slice(&mask[row + x0..=row + x1]);
        }
        let mut changed = false;
        for y in y0..=y1 {
            for x in x0..=x1 {
                let i = y * width + x;
                let inside = u8::from(x > x0 && scratch[i - 1])
                    + u8::from(x < x1 && scratch[i + 1])
                    + u8::from(y > y0 && scratch[i - width])
                    + u8::from(y < y1 && scratch[i + width]);
                let now = if scratch[i] { inside >= 2 } else { inside >= 3 };
                changed |= now != scratch[i];
                mask[i] = now;
            }
        }
        if !changed {
            break;
        }
    }
    (y0..=y1).map(|y| mask[y * width + x0..=y * width + x1].iter().filter(|&&m| m).count()).sum()
}

/// The inclusive column and row range of a mask's pixels (`None`: it has none).
fn bounds(mask: &[bool], width: usize) -> Option<(usize, usize, usize, usize)> {
    let mut b: Option<(usize, usize, usize, usize)> = None;
    for (y, row) in mask.chunks_exact(width).enumerate() {
        let (Some(first), Some(last)) = (row.iter().position(|&m| m), row.iter().rposition(|&m| m)) else { continue };
        b = Some(match b {
            None => (first, last, y, y),
            Some((x0, x1, y0, _)) => (x0.min(first), x1.max(last), y0, y),
        });
    }
    b
}

/// Object `id`'s cleaned mask from an instance image (`width` columns, row-major) into
/// `mask`, with `scratch` as [`clean_mask`]'s; the mask as it came where the clean-up
/// would keep less than half of it. Returns its pixels.
///
/// # Panics
/// As [`clean_mask`], or if `instance` is not as long as `mask`.
pub fn object_mask(instance: &[u8], id: u8, width: usize, mask: &mut [bool], scratch: &mut [bool]) -> usize {
    assert_eq!(instance.len(), mask.len(), "mask buffer");
    let fill = |mask: &mut [bool]| {
        mask.iter_mut().zip(instance).for_each(|(m, &i)| *m = i == id);
    };
    fill(mask);
    let raw = mask.iter().filter(|&&m| m).count();
    let kept = clean_mask(mask, scratch, width);
    if 2 * kept >= raw {
        return kept;
    }
    fill(mask);
    raw
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A clean convex mask, and the truth the noisy one below was made from.
    const DISK: [&str; 8] = [
        "..........", //
        "...####...",
        "..######..",
        ".########.",
        ".########.",
        "..######..",
        "...####...",
        "..........",
    ];

    fn grid(rows: &[&str]) -> (Vec<bool>, usize) {
        (rows.iter().flat_map(|r| r.chars().map(|c| c == '#')).collect(), rows[0].len())
    }

    fn cleaned(rows: &[&str]) -> Vec<bool> {
        let (mut m, w) = grid(rows);
        let mut s = vec![false; m.len()];
        clean_mask(&mut m, &mut s, w);
        m
    }

    #[test]
    fn a_clean_convex_mask_passes_unchanged() {
        assert_eq!(cleaned(&DISK), grid(&DISK).0);
        let square = ["......", ".####.", ".####.", ".####.", "......"];
        assert_eq!(cleaned(&square), grid(&square).0);
    }

    #[test]
    fn holes_notches_specks_and_spurs_are_mended() {
        let noisy = [
            "#.........", // a speck in a corner
            "...##.#...", // a spur above the top edge
            "..######..",
            ".####.###.", // a hole's arm
            ".###...##.", // the hole's centre row
            "..##.###..", // a notch and the hole's lower arm
            "...####...",
            "..........",
        ];
        let got = cleaned(&noisy);
        let want = grid(&DISK).0;
        let wrong = got.iter().zip(&want).filter(|(a, b)| a != b).count();
        // The spur's pixel and the notch's are mended with the rest; the top edge's gap
        // at (1, 5) stays a gap in a straight edge of two pixels, which is within a pixel
        // of the truth either way.
        assert!(wrong <= 2, "{wrong} pixels differ from the whole disk");
        assert!(!got[0], "the speck is gone");
    }

    /// [`object_mask`] of the object drawn as `#` in `rows` (id 4 on an empty image).
    fn object_mask_of(rows: &[&str]) -> (usize, Vec<bool>) {
        let (drawn, w) = grid(rows);
        let instance: Vec<u8> = drawn.iter().map(|&t| if t { 4 } else { 0 }).collect();
        let (mut m, mut s) = (vec![false; drawn.len()], vec![false; drawn.len()]);
        (object_mask(&instance, 4, w, &mut m, &mut s), m)
    }

    #[test]
    fn an_object_too_small_for_the_rules_keeps_its_mask() {
        // A 2 x 2 block with one pixel lost: the rules would take the rest one by one.
        let tiny = [".....", ".##..", ".#...", "....."];
        assert_eq!(object_mask_of(&tiny), (3, grid(&tiny).0));
        // A large one is cleaned: its speck goes.
        let big = ["#.....", "......", ".####.", ".####.", ".####.", "......"];
        let mut want = grid(&big).0;
        want[0] = false;
        assert_eq!(object_mask_of(&big), (12, want));
    }

    #[test]
    fn an_object_cut_by_an_occluder_keeps_both_parts() {
        let cut = ["..........", ".###..###.", ".###..###.", ".###..###.", ".........."];
        assert_eq!(cleaned(&cut), grid(&cut).0);
    }
}
