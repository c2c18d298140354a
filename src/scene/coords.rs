//! A point or vector as a scene file writes it.

use serde::{Deserialize, Serialize};

/// A point or vector as a scene file writes it: `[x, y]` or `[x, y, z]`. Up to three
/// coordinates are held inline, so that a scene of a million points parses without a million
/// allocations; a longer list is kept whole, for validation to report its length.
#[derive(Clone)]
pub struct Coords(CoordsRepr);

#[derive(Clone)]
enum CoordsRepr {
    Inline { len: u8, values: [f64; 3] },
    Long(Vec<f64>),
}

impl Coords {
    /// The coordinates as written.
    pub fn as_slice(&self) -> &[f64] {
        match &self.0 {
            CoordsRepr::Inline { len, values } => &values[..usize::from(*len)],
            CoordsRepr::Long(v) => v,
        }
    }

    /// The coordinates, to change in place.
    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        match &mut self.0 {
            CoordsRepr::Inline { len, values } => &mut values[..usize::from(*len)],
            CoordsRepr::Long(v) => v,
        }
    }
}

/// A `Coords` reads and writes as the slice of its coordinates, as the `Vec<f64>` it replaces.
impl std::ops::Deref for Coords {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        self.as_slice()
    }
}

impl std::ops::DerefMut for Coords {
    fn deref_mut(&mut self) -> &mut [f64] {
        self.as_mut_slice()
    }
}

impl From<&[f64]> for Coords {
    fn from(v: &[f64]) -> Coords {
        if v.len() > 3 {
            return Coords(CoordsRepr::Long(v.to_vec()));
        }
        let mut values = [0.0; 3];
        values[..v.len()].copy_from_slice(v);
        Coords(CoordsRepr::Inline {
            len: v.len() as u8,
            values,
        })
    }
}

impl From<Vec<f64>> for Coords {
    fn from(v: Vec<f64>) -> Coords {
        Coords::from(v.as_slice())
    }
}

impl<const N: usize> From<[f64; N]> for Coords {
    fn from(v: [f64; N]) -> Coords {
        Coords::from(v.as_slice())
    }
}

impl PartialEq for Coords {
    fn eq(&self, other: &Coords) -> bool {
        self.as_slice() == other.as_slice()
    }
}

impl std::fmt::Debug for Coords {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.as_slice().fmt(f)
    }
}

impl Serialize for Coords {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.as_slice().serialize(s)
    }
}

impl<'de> Deserialize<'de> for Coords {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Coords, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = Coords;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                // The words of `Vec<f64>`'s visitor, which error messages rewrite.
                f.write_str("a sequence")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Coords, A::Error> {
                let (mut values, mut len) = ([0.0; 3], 0);
                while let Some(x) = seq.next_element::<f64>()? {
                    if len == 3 {
                        // A fourth coordinate: the list is kept whole, allocated only now.
                        let mut long = values.to_vec();
                        long.push(x);
                        while let Some(x) = seq.next_element::<f64>()? {
                            long.push(x);
                        }
                        return Ok(Coords(CoordsRepr::Long(long)));
                    }
                    values[len] = x;
                    len += 1;
                }
                Ok(Coords(CoordsRepr::Inline {
                    len: len as u8,
                    values,
                }))
            }
        }
        d.deserialize_seq(Visit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::SceneError;
    use crate::kind::KindName;
    use crate::scene::CurveSpec;

    /// Coordinates of every count parse to what was written and serialise back to it; only two
    /// or three validate, and the error names the count that was given.
    #[test]
    fn coordinates_of_any_count_round_trip() {
        for n in 0..=5 {
            let values: Vec<f64> = (0..n).map(|i| 0.5 + i as f64).collect();
            let json = serde_json::to_string(&values).unwrap();
            let c: Coords = serde_json::from_str(&json).unwrap();
            assert_eq!(c.as_slice(), values.as_slice());
            assert_eq!(c, Coords::from(values.clone()));
            assert_eq!(serde_json::to_string(&c).unwrap(), json);
            assert_eq!(format!("{c:?}"), format!("{values:?}"));
            let spec = CurveSpec::new(KindName::Linear, [c.clone(), [9.0, 9.0].into()]);
            match (n, spec.validate(0)) {
                (2 | 3, Ok(curve)) => assert_eq!(curve.points[0].x, 0.5),
                (_, Err(SceneError::Dimension { len, .. })) => assert_eq!(len, n),
                (_, other) => panic!("{n} coordinates: {other:?}"),
            }
        }
        assert!(serde_json::from_str::<Coords>("[1, \"a\"]").is_err());
    }
}
