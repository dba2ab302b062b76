//! CRC-32 (IEEE 802.3, reflected, the zlib/PNG polynomial) over the artifact's bytes.
//! A CRC detects every single-byte change and every burst up to 32 bits, which is what
//! a file copied between a workstation and a robot PC needs; it is not a signature.
//! Slicing-by-8 keeps checking a multi-megabyte artifact well under a millisecond per
//! megabyte.

const POLY: u32 = 0xEDB8_8320;

const TABLES: [[u32; 256]; 8] = {
    let mut t = [[0u32; 256]; 8];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 { POLY ^ (c >> 1) } else { c >> 1 };
            k += 1;
        }
        t[0][i] = c;
        i += 1;
    }
    let mut s = 1;
    while s < 8 {
        let mut i = 0;
        while i < 256 {
            let prev = t[s - 1][i];
            t[s][i] = (prev >> 8) ^ t[0][(prev & 0xFF) as usize];
            i += 1;
        }
        s += 1;
    }
    t
};

fn byte(c: u32, b: u8) -> u32 {
    TABLES[0][((c ^ u32::from(b)) & 0xFF) as usize] ^ (c >> 8)
}

/// CRC-32 of `bytes`.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    let mut chunks = bytes.chunks_exact(8);
    for ch in &mut chunks {
        let one = u32::from_le_bytes([ch[0], ch[1], ch[2], ch[3]]) ^ c;
        let two = u32::from_le_bytes([ch[4], ch[5], ch[6], ch[7]]);
        let t = &TABLES;
        c = t[7][(one & 0xFF) as usize]
            ^ t[6][((one >> 8) & 0xFF) as usize]
            ^ t[5][((one >> 16) & 0xFF) as usize]
            ^ t[4][(one >> 24) as usize]
            ^ t[3][(two & 0xFF) as usize]
            ^ t[2][((two >> 8) & 0xFF) as usize]
            ^ t[1][((two >> 16) & 0xFF) as usize]
            ^ t[0][(two >> 24) as usize];
    }
    for &b in chunks.remainder() {
        c = byte(c, b);
    }
    !c
}

#[cfg(test)]
mod tests {
    use super::{byte, crc32};

    #[test]
    fn known_vectors() {
        // The check value of CRC-32/ISO-HDLC.
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }

    #[test]
    fn sliced_equals_bytewise_at_every_alignment() {
        let data: [u8; 67] = core::array::from_fn(|i| (i as u8).wrapping_mul(37) ^ 0x5A);
        for start in 0..8 {
            for end in start..data.len() {
                let s = &data[start..end];
                let slow = !s.iter().fold(!0u32, |c, &b| byte(c, b));
                assert_eq!(crc32(s), slow, "{start}..{end}");
            }
        }
    }
}
