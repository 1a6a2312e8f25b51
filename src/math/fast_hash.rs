//! A multiply-rotate hash for the maps and sets of the geometry code, which
//! key on voxel cells, edges and bit patterns. They only look keys up, so their
//! order never shows; the default hasher would cost more than the searches
//! themselves, and crafted collisions could only slow them down.

use std::hash::{BuildHasherDefault, Hasher};

#[derive(Default)]
pub struct FastHasher(u64);

impl Hasher for FastHasher {
    fn finish(&self) -> u64 {
        // The multiply leaves the low bits, which pick the bucket, weak
        // for keys whose low bits are alike (cells, f64 bit patterns).
        self.0 ^ (self.0 >> 29)
    }

    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }

    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x517C_C1B7_2722_0A95);
    }

    fn write_u32(&mut self, x: u32) {
        self.write_u64(x.into());
    }

    fn write_i64(&mut self, x: i64) {
        self.write_u64(x as u64);
    }
}

/// For `HashMap::with_hasher` / `HashSet::with_hasher` and their `default()`.
pub type Fast = BuildHasherDefault<FastHasher>;

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn distinct_keys_stay_distinct() {
        let mut s: HashSet<[i64; 3], Fast> = HashSet::default();
        for x in -20..20 {
            for y in -20..20 {
                assert!(s.insert([x, y, x ^ y]));
            }
        }
        assert_eq!(s.len(), 1600);
        assert!(s.contains(&[-3, 5, -3 ^ 5]) && !s.contains(&[100, 0, 0]));
    }
}
