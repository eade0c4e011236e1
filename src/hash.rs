//! The state hash: a 64-bit digest of every bit of the simulation state.
//!
//! Bytes are fed little-endian, and every sequence is preceded by its length, so that two
//! states hash alike only if they are equal field by field. The mixing is a word-wise
//! multiply-rotate (our own code, not `DefaultHasher`, whose algorithm may change between
//! Rust releases) with a final avalanche; it is for regression, not for security.

#[derive(Clone, Debug)]
pub struct StateHasher {
    h: u64,
    buf: u64,
    nbuf: u32,
    len: u64,
}

const K: u64 = 0x9E37_79B9_7F4A_7C15;

impl Default for StateHasher {
    fn default() -> Self {
        Self::new()
    }
}

impl StateHasher {
    pub fn new() -> Self {
        StateHasher {
            h: 0x6B61_656E_0000_0001, // "kaen"
            buf: 0,
            nbuf: 0,
            len: 0,
        }
    }

    #[inline]
    fn mix(&mut self, w: u64) {
        self.h = (self.h ^ w).wrapping_mul(K).rotate_left(29) ^ (self.h >> 17);
    }

    #[inline]
    pub fn write_bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.buf |= (b as u64) << (8 * self.nbuf);
            self.nbuf += 1;
            if self.nbuf == 8 {
                let w = self.buf;
                self.mix(w);
                self.buf = 0;
                self.nbuf = 0;
            }
        }
        self.len = self.len.wrapping_add(bytes.len() as u64);
    }

    pub fn write_u64(&mut self, v: u64) {
        self.write_bytes(&v.to_le_bytes());
    }
    pub fn write_u32(&mut self, v: u32) {
        self.write_bytes(&v.to_le_bytes());
    }
    pub fn write_u8(&mut self, v: u8) {
        self.write_bytes(&[v]);
    }
    /// A length prefix for a sequence.
    pub fn write_len(&mut self, n: usize) {
        self.write_u64(n as u64);
    }

    pub fn finish(&self) -> u64 {
        let mut s = self.clone();
        let tail = s.buf ^ ((s.nbuf as u64) << 56);
        s.mix(tail);
        s.mix(s.len);
        let mut z = s.h;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

/// 16 lowercase hex digits, as in `stats.csv` and `summary.json`.
pub fn hex(h: u64) -> String {
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn length_and_order_matter() {
        let h = |parts: &[&[u8]]| {
            let mut s = StateHasher::new();
            for p in parts {
                s.write_len(p.len());
                s.write_bytes(p);
            }
            s.finish()
        };
        assert_ne!(h(&[b"ab", b"c"]), h(&[b"a", b"bc"]));
        assert_ne!(h(&[b"ab"]), h(&[b"ba"]));
        assert_ne!(h(&[b""]), h(&[]));
        assert_eq!(h(&[b"kaen"]), h(&[b"kaen"]));
    }
}
