//! The fuzz input read as little-endian f64 bit patterns (shared by the
//! targets that take numbers).

/// Every whole 8-byte chunk of `data` as an `f64`.
pub fn numbers(data: &[u8]) -> Vec<f64> {
    data.chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
        .collect()
}
