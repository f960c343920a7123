//! Fixed-length arrays read exactly: serde's `[f64; N]` stops after N elements and the TOML
//! deserialiser does not complain about the rest, so `axis = [1, 0, 0, 7]` would pass.
//! These readers take the whole list and refuse any other length (the error carries the
//! value's position: "invalid length 4, expected an array of length 3").
use serde::de::{Deserializer, Error as _};
use serde::Deserialize;

/// Exactly N numbers.
struct Numbers(usize);

impl serde::de::Expected for Numbers {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "an array of length {} (numbers)", self.0)
    }
}

/// Exactly N rows of N numbers.
struct Rows(usize);

impl serde::de::Expected for Rows {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "an array of length {0} of arrays of length {0} (numbers)",
            self.0
        )
    }
}

fn exact<E: serde::de::Error, const N: usize>(v: Vec<f64>) -> Result<[f64; N], E> {
    let len = v.len();
    v.try_into()
        .map_err(|_| E::invalid_length(len, &Numbers(N)))
}

/// `[f64; N]` from a list of exactly N numbers.
pub fn array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    exact(Vec::<f64>::deserialize(d)?)
}

/// `Option<[f64; N]>` from a list of exactly N numbers (use with `#[serde(default)]`).
pub fn opt_array<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<Option<[f64; N]>, D::Error> {
    Option::<Vec<f64>>::deserialize(d)?.map(exact).transpose()
}

/// A 3 x 3 matrix from exactly three rows of three numbers.
pub fn matrix3<'de, D: Deserializer<'de>>(d: D) -> Result<[[f64; 3]; 3], D::Error> {
    let rows = Vec::<Vec<f64>>::deserialize(d)?;
    if rows.len() != 3 || rows.iter().any(|r| r.len() != 3) {
        let len = if rows.len() != 3 {
            rows.len()
        } else {
            rows.iter().map(Vec::len).find(|&l| l != 3).unwrap_or(0)
        };
        return Err(D::Error::invalid_length(len, &Rows(3)));
    }
    Ok([0, 1, 2].map(|i| [rows[i][0], rows[i][1], rows[i][2]]))
}
