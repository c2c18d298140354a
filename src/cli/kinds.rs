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
        KindName::Nurbs => "degree + 1 or more".to_string(),
        _ => format!("at least {need}"),
    }
}

/// The fields that shape a kind besides its points and `ends`.
fn parameters(kind: KindName) -> &'static str {
    match kind {
        KindName::Hermite => "tangents",
        KindName::CatmullRom => "alpha (0 uniform, 0.5 centripetal, 1 chordal)",
        KindName::Cardinal => "tension, bias, alpha",
        KindName::KochanekBartels => "tension, bias, continuity or tcb, alpha",
        KindName::Natural => "start_tangent, end_tangent (clamped)",
        KindName::Nurbs => "degree (1-3), knots, weights, weighted_points",
        _ => "",
    }
}

/// `splinetess kinds`: one line per kind and end condition (the kind's default first), the
/// kind's parameters on its first line.
pub fn kinds_table() -> String {
    let mut out = format!(
        "{:<22} {:<8} {:<27} {}\n",
        "kind", "ends", "points", "parameters"
    );
    for kind in KindName::ALL {
        for (i, &ends) in kind.ends().iter().enumerate() {
            let (name, default, params) = match i {
                0 => (kind.as_str(), " (default)", parameters(kind)),
                _ => ("", "", ""),
            };
            let points = format!("{}{default}", point_rule(kind, ends));
            let line = format!("{name:<22} {:<8} {points:<27} {params}", ends.as_str());
            out.push_str(line.trim_end());
            out.push('\n');
        }
    }
    out
}
