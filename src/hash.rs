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

    /// Bytes go into 64-bit words, little-endian, each word mixed when full. Eight bytes at
    /// a time where the input has them: with r bytes already in the word, each eight
    /// complete it and leave their last r in it, the same words as byte by byte, so the
    /// same hash, in a fraction of the time (the state is hashed every step; long inputs
    /// come from `write_all`). A last four go in at once where they fit the word.
    #[inline]
    pub fn write_bytes(&mut self, bytes: &[u8]) {
        self.len = self.len.wrapping_add(bytes.len() as u64);
        let mut words = bytes.chunks_exact(8);
        let word = |w: &[u8]| u64::from_le_bytes(w.try_into().expect("eight bytes"));
        if self.nbuf == 0 {
            for w in &mut words {
                self.mix(word(w));
            }
        } else {
            let s = 8 * self.nbuf;
            for w in &mut words {
                let w = word(w);
                let full = self.buf | (w << s);
                self.mix(full);
                self.buf = w >> (64 - s);
            }
        }
        let mut rest = words.remainder();
        if rest.len() >= 4 && self.nbuf <= 4 {
            self.push(
                u32::from_le_bytes([rest[0], rest[1], rest[2], rest[3]]) as u64,
                4,
            );
            rest = &rest[4..];
        }
        for &b in rest {
            self.push(b as u64, 1);
        }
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

/// Writes each item's `size` bytes (by `put`) through a 4 KB buffer: the same byte stream
/// as one write per item, so the same hash and the same tape, but long writes, which the
/// hasher takes a word at a time (one write per number was most of the time of hashing
/// 10^5 particles every step).
pub fn write_all<S: StateSink + ?Sized, T: Copy>(
    out: &mut S,
    items: &[T],
    size: usize,
    put: impl Fn(T, &mut [u8]),
) {
    const BUF: usize = 4096;
    assert!((1..=BUF).contains(&size));
    let mut buf = [0u8; BUF];
    for chunk in items.chunks(BUF / size) {
        for (k, &item) in chunk.iter().enumerate() {
            put(item, &mut buf[k * size..(k + 1) * size]);
        }
        out.write_bytes(&buf[..chunk.len() * size]);
    }
}

/// A sink that fills a slice from its start (for an item's bytes in `write_all`).
pub struct SliceSink<'a>(pub &'a mut [u8]);

impl StateSink for SliceSink<'_> {
    fn write_bytes(&mut self, bytes: &[u8]) {
        let rest = std::mem::take(&mut self.0);
        let (head, tail) = rest.split_at_mut(bytes.len());
        head.copy_from_slice(bytes);
        self.0 = tail;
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
        // Splits of the data into pieces of 1 to 13 bytes and of 1 to 40 (whole words after
        // any number of bytes in the word), in a fixed pseudo-random order.
        let mut seed = 7u32;
        for (n, most) in [0, 1, 3, 7, 8, 9, 15, 16, 17, 63, 64, 65, 200]
            .into_iter()
            .flat_map(|n| [(n, 13), (n, 40)])
        {
            let want = bytewise(&data[..n]);
            for _ in 0..20 {
                let mut s = StateHasher::new();
                let mut at = 0;
                while at < n {
                    seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                    let k = (1 + (seed >> 16) % most) as usize;
                    let end = (at + k).min(n);
                    s.write_bytes(&data[at..end]);
                    at = end;
                }
                assert_eq!(s.finish(), want, "{n} bytes");
            }
        }
    }
}
