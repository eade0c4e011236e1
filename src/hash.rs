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

    /// Bytes go into 64-bit words, little-endian, each word mixed when full. Fields of 4
    /// and 8 bytes (every number, id and counter of the state) go in 4 at a time: the same
    /// words as byte by byte, so the same hash, in a fraction of the time (the state is
    /// hashed every step).
    #[inline]
    pub fn write_bytes(&mut self, bytes: &[u8]) {
        if bytes.len().is_multiple_of(4) {
            for c in bytes.chunks_exact(4) {
                self.write4([c[0], c[1], c[2], c[3]]);
            }
            return;
        }
        for &b in bytes {
            self.push(b as u64, 1);
        }
        self.len = self.len.wrapping_add(bytes.len() as u64);
    }

    /// `n` bytes (little-endian in `v`, n + nbuf <= 8 or a whole byte) into the word, which
    /// is mixed when full.
    #[inline(always)]
    fn push(&mut self, v: u64, n: u32) {
        self.buf |= v << (8 * self.nbuf);
        self.nbuf += n;
        if self.nbuf == 8 {
            let w = self.buf;
            self.mix(w);
            self.buf = 0;
            self.nbuf = 0;
        }
    }

    /// Four bytes: at once when they fit the word (nbuf is 0 or 4 for any state made of
    /// 4- and 8-byte fields), else a byte at a time; the same words either way.
    #[inline]
    fn write4(&mut self, v: [u8; 4]) {
        if self.nbuf <= 4 {
            self.push(u32::from_le_bytes(v) as u64, 4);
        } else {
            for b in v {
                self.push(b as u64, 1);
            }
        }
        self.len = self.len.wrapping_add(4);
    }

    pub fn write_u64(&mut self, v: u64) {
        self.write_bytes(&v.to_le_bytes());
    }
    pub fn write_u32(&mut self, v: u32) {
        self.write4(v.to_le_bytes());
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

/// Where the state's bytes go, field by field: the hasher, or a checkpoint's tape (a
/// `Vec<u8>`), which is then exactly the byte stream the state hash digests.
pub trait StateSink {
    fn write_bytes(&mut self, bytes: &[u8]);
    fn write_u64(&mut self, v: u64) {
        self.write_bytes(&v.to_le_bytes());
    }
    fn write_u32(&mut self, v: u32) {
        self.write_bytes(&v.to_le_bytes());
    }
    fn write_u8(&mut self, v: u8) {
        self.write_bytes(&[v]);
    }
    /// A length prefix for a sequence.
    fn write_len(&mut self, n: usize) {
        self.write_u64(n as u64);
    }
}

impl StateSink for StateHasher {
    #[inline]
    fn write_bytes(&mut self, bytes: &[u8]) {
        StateHasher::write_bytes(self, bytes)
    }
    #[inline]
    fn write_u32(&mut self, v: u32) {
        StateHasher::write_u32(self, v)
    }
}

impl StateSink for Vec<u8> {
    fn write_bytes(&mut self, bytes: &[u8]) {
        self.extend_from_slice(bytes);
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

    /// The words a byte at a time, as the hash is defined: what `write_bytes` must equal.
    fn bytewise(bytes: &[u8]) -> u64 {
        let mut s = StateHasher::new();
        for &b in bytes {
            s.buf |= (b as u64) << (8 * s.nbuf);
            s.nbuf += 1;
            if s.nbuf == 8 {
                let w = s.buf;
                s.mix(w);
                s.buf = 0;
                s.nbuf = 0;
            }
        }
        s.len = bytes.len() as u64;
        s.finish()
    }

    #[test]
    fn chunked_writes_hash_as_byte_by_byte() {
        let data: Vec<u8> = (0..200u32)
            .map(|i| (i.wrapping_mul(151) ^ (i >> 3)) as u8)
            .collect();
        // Every split of the data into pieces of 1 to 13 bytes, in a fixed pseudo-random order.
        let mut seed = 7u32;
        for n in [0, 1, 3, 7, 8, 9, 15, 16, 17, 63, 64, 65, 200] {
            let want = bytewise(&data[..n]);
            for _ in 0..20 {
                let mut s = StateHasher::new();
                let mut at = 0;
                while at < n {
                    seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                    let k = (1 + (seed >> 16) % 13) as usize;
                    let end = (at + k).min(n);
                    s.write_bytes(&data[at..end]);
                    at = end;
                }
                assert_eq!(s.finish(), want, "{n} bytes");
            }
        }
    }
}
