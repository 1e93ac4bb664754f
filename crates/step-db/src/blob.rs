//! Serde for the big motion arrays: a little-endian `f64` byte blob in
//! binary formats (decoded in one pass, several times faster than element
//! by element), an ordinary sequence in human-readable ones (RON).

use glam::{DQuat, DVec3};
use serde::de::Visitor;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Types stored as a fixed number of `f64`s.
pub trait Floats: Sized + Copy {
    const N: usize;
    fn write(&self, out: &mut Vec<u8>);
    fn read(f: &[f64]) -> Self;
}

impl Floats for DVec3 {
    const N: usize = 3;
    fn write(&self, out: &mut Vec<u8>) {
        for v in self.to_array() {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    fn read(f: &[f64]) -> Self {
        DVec3::new(f[0], f[1], f[2])
    }
}

impl Floats for DQuat {
    const N: usize = 4;
    fn write(&self, out: &mut Vec<u8>) {
        for v in self.to_array() {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    fn read(f: &[f64]) -> Self {
        DQuat::from_xyzw(f[0], f[1], f[2], f[3])
    }
}

pub fn serialize<T: Floats + Serialize, S: Serializer>(v: &[T], s: S) -> Result<S::Ok, S::Error> {
    if s.is_human_readable() {
        return v.serialize(s);
    }
    let mut out = Vec::with_capacity(v.len() * T::N * 8);
    for x in v {
        x.write(&mut out);
    }
    s.serialize_bytes(&out)
}

struct BlobVisitor<T>(std::marker::PhantomData<T>);

impl<T: Floats> Visitor<'_> for BlobVisitor<T> {
    type Value = Vec<T>;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "a byte blob of {}-float records", T::N)
    }
    fn visit_bytes<E: serde::de::Error>(self, b: &[u8]) -> Result<Vec<T>, E> {
        let record = T::N * 8;
        if !b.len().is_multiple_of(record) {
            return Err(E::custom(format!(
                "blob of {} bytes is not a whole number of {record}-byte records",
                b.len()
            )));
        }
        let mut floats = [0.0f64; 4];
        Ok(b.chunks_exact(record)
            .map(|c| {
                for (k, w) in c.chunks_exact(8).enumerate() {
                    let mut a = [0u8; 8];
                    a.copy_from_slice(w);
                    floats[k] = f64::from_le_bytes(a);
                }
                T::read(&floats[..T::N])
            })
            .collect())
    }
    fn visit_byte_buf<E: serde::de::Error>(self, b: Vec<u8>) -> Result<Vec<T>, E> {
        self.visit_bytes(&b)
    }
}

pub fn deserialize<'de, T, D>(d: D) -> Result<Vec<T>, D::Error>
where
    T: Floats + Deserialize<'de>,
    D: Deserializer<'de>,
{
    if d.is_human_readable() {
        let v = Vec::<T>::deserialize(d)?;
        return Ok(v);
    }
    d.deserialize_bytes(BlobVisitor(std::marker::PhantomData))
}
