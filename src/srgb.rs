//! The arithmetic of sRGB colours: the transfer function between stored values and linear
//! light, and WCAG's relative luminance and contrast ratio. (Reading a colour from a scene file
//! is `scene::color`.)

/// An sRGB-encoded value in `[0, 1]` to linear light (the sRGB transfer function).
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear light in `[0, 1]` to its sRGB encoding.
pub fn linear_to_srgb(l: f32) -> f32 {
    let l = l.clamp(0.0, 1.0);
    if l <= 0.003_130_8 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

/// WCAG relative luminance of an sRGB colour.
pub fn luminance(rgb: [f32; 3]) -> f64 {
    let lin = |c: f32| srgb_to_linear(c) as f64;
    0.2126 * lin(rgb[0]) + 0.7152 * lin(rgb[1]) + 0.0722 * lin(rgb[2])
}

/// WCAG contrast ratio `(L₁ + 0.05) / (L₂ + 0.05)` of two colours, lighter over darker.
pub fn contrast(a: [f32; 3], b: [f32; 3]) -> f64 {
    let (la, lb) = (luminance(a), luminance(b));
    (la.max(lb) + 0.05) / (la.min(lb) + 0.05)
}
