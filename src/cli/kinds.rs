//! `splinetess kinds`: the curve kinds, their end conditions and the points each needs.

use splinetess::kind::{Ends, KindName};

/// The point-count rule of a kind with an end condition, in the scene validator's terms.
fn point_rule(kind: KindName, ends: Ends) -> String {
    let need = kind.min_points(ends);
    let closed = ends == Ends::Closed;
    match kind {
        KindName::Bezier if closed => format!("3k, at least {need}"),
        KindName::Bezier => format!("3k+1, at least {need}"),
        KindName::Quadratic if closed => format!("2k, at least {need}"),
        KindName::Quadratic => format!("2k+1, at least {need}"),
        KindName::QuadraticDerivatives => format!("3k, at least {need}"),
        KindName::Lagrange => format!("{need} to {}", splinetess::scene::MAX_LAGRANGE_POINTS),
        _ => format!("at least {need}"),
    }
}

/// `splinetess kinds`: one line per kind and end condition (the kind's default first).
pub fn kinds_table() -> String {
    let mut out = format!("{:<22} {:<8} {}\n", "kind", "ends", "points");
    for kind in KindName::ALL {
        for (i, &ends) in kind.ends().iter().enumerate() {
            let name = if i == 0 { kind.as_str() } else { "" };
            let default = if i == 0 { " (default)" } else { "" };
            out.push_str(&format!(
                "{name:<22} {:<8} {}{default}\n",
                ends.as_str(),
                point_rule(kind, ends)
            ));
        }
    }
    out
}
