//! Colours as scenes write them: hex strings or float lists, sRGB.

use super::ColorSpec;
use crate::display::{quoted, Num};

/// Parses `#rrggbb`, `#rrggbbaa` or 3/4 floats in `[0, 1]`.
pub fn parse_color(c: &ColorSpec) -> Result<[f32; 4], String> {
    match c {
        ColorSpec::Hex(s) => {
            let hex = s
                .strip_prefix('#')
                .ok_or_else(|| format!("{} does not start with '#'", quoted(s)))?;
            if !(hex.len() == 6 || hex.len() == 8) || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
                return Err(format!("{} is not #rrggbb or #rrggbbaa", quoted(s)));
            }
            let mut out = [1.0f32; 4];
            for (i, o) in out.iter_mut().enumerate().take(hex.len() / 2) {
                let byte = u8::from_str_radix(&hex[2 * i..2 * i + 2], 16)
                    .map_err(|_| format!("{} is not hexadecimal", quoted(s)))?;
                *o = byte as f32 / 255.0;
            }
            Ok(out)
        }
        ColorSpec::Floats(v) => {
            if !(v.len() == 3 || v.len() == 4) {
                return Err(format!("{} numbers given; expected 3 or 4", v.len()));
            }
            if let Some((i, x)) = v
                .iter()
                .enumerate()
                .find(|(_, x)| !(0.0..=1.0).contains(*x))
            {
                let name = ["red", "green", "blue", "alpha"][i];
                return Err(format!(
                    "component {} ({name}) is {}, outside [0, 1]",
                    i + 1,
                    Num(*x)
                ));
            }
            let mut out = [1.0f32; 4];
            for (o, x) in out.iter_mut().zip(v) {
                *o = *x as f32;
            }
            Ok(out)
        }
    }
}
