//! The binary encoding of the control messages and of the checkpoint states: serde + bincode 2.
//!
//! This is the only module of the workspace that names `bincode`, so the encoding can be
//! replaced without touching any solver. bincode is not self-describing: a type encoded here
//! is decoded by the same type only (fields are appended, never reordered or removed, and
//! `#[serde(skip…)]` attributes must not be used on such types).

use serde::Serialize;
use serde::de::DeserializeOwned;

/// Encodes `value` (bincode's standard configuration: little-endian, variable-length integers).
pub fn to_bytes<T: Serialize + ?Sized>(value: &T) -> Result<Vec<u8>, String> {
    bincode::serde::encode_to_vec(value, bincode::config::standard()).map_err(|e| e.to_string())
}

/// Appends the encoding of `value` to `out`.
pub fn append_bytes<T: Serialize + ?Sized>(value: &T, out: &mut Vec<u8>) -> Result<(), String> {
    bincode::serde::encode_into_std_write(value, out, bincode::config::standard())
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// Decodes a `T` from the start of `bytes`; returns it with the number of bytes read.
pub fn from_bytes_prefix<T: DeserializeOwned>(bytes: &[u8]) -> Result<(T, usize), String> {
    bincode::serde::decode_from_slice(bytes, bincode::config::standard()).map_err(|e| e.to_string())
}

/// Decodes a `T` that fills `bytes` exactly (trailing bytes are an error).
pub fn from_bytes<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    let (value, read) = from_bytes_prefix(bytes)?;
    if read != bytes.len() {
        return Err(format!(
            "{} bytes left over after the value ({} read)",
            bytes.len() - read,
            read
        ));
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_round_trip_bit_for_bit_and_leftovers_are_refused() {
        let v: (Vec<[f64; 3]>, f64, String) = (
            vec![[0.1, -0.0, f64::MIN_POSITIVE], [1e300, f64::NAN, -7.5]],
            f64::INFINITY,
            "prism".into(),
        );
        let bytes = to_bytes(&v).unwrap();
        let back: (Vec<[f64; 3]>, f64, String) = from_bytes(&bytes).unwrap();
        let bits =
            |a: &[[f64; 3]]| -> Vec<u64> { a.iter().flatten().map(|x| x.to_bits()).collect() };
        assert_eq!(bits(&v.0), bits(&back.0));
        assert_eq!(v.1.to_bits(), back.1.to_bits());
        assert_eq!(v.2, back.2);
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(from_bytes::<(Vec<[f64; 3]>, f64, String)>(&longer).is_err());
        assert!(from_bytes::<(Vec<[f64; 3]>, f64, String)>(&bytes[..bytes.len() - 1]).is_err());
        let mut out = vec![9u8];
        append_bytes(&v.2, &mut out).unwrap();
        assert_eq!(&out[1..], &to_bytes(&v.2).unwrap()[..]);
    }
}
