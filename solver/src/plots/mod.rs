//! SVG pictures of a material's characterization: polar plots of directional limits
//! (paper Fig. 6 b–d) and projections of strain-space boundaries (Fig. 4). Plain
//! data in, SVG text out.

mod polar;
mod projections;
mod svg;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod xml_check;

pub use polar::polar_plot_svg;
pub use projections::projections_svg;

use crate::metrics::LimitsReport;

/// The limit plots of a report as (file name, SVG text): `stretch_polar.svg`
/// (stretch and compression limits and the range c, Fig. 6 b),
/// `bend_principal_polar.svg` (principal curvature at the + and − bending limits,
/// Fig. 6 c) and `bend_orthogonal_polar.svg` (the orthogonal curvature there,
/// Fig. 6 d).
pub fn limits_svgs(report: &LimitsReport) -> Vec<(String, String)> {
    let in_plane = |value: fn(&crate::metrics::InPlaneRow) -> f64| -> Vec<(f64, f64)> {
        report.in_plane.iter().map(|r| (r.theta, value(r))).collect()
    };
    let bending = |value: fn(&crate::metrics::BendingRow) -> f64| -> Vec<(f64, f64)> {
        report.bending.iter().map(|r| (r.theta, value(r))).collect()
    };
    let stretch = polar_plot_svg(
        "In-plane limits under uniaxial stretch (orthogonal free)",
        &[
            ("stretch limit εs".to_string(), in_plane(|r| r.stretch)),
            ("compression limit εc".to_string(), in_plane(|r| r.compress)),
            ("range c = (εs − εc)/(1 + εc)".to_string(), in_plane(|r| r.cauchy_range)),
        ],
        report.in_plane_units,
    );
    let principal = polar_plot_svg(
        "Principal curvature limits under uniaxial bending",
        &[
            ("positive bending limit".to_string(), bending(|r| r.positive_principal)),
            ("negative bending limit".to_string(), bending(|r| r.negative_principal)),
        ],
        report.bending_units,
    );
    let orthogonal = polar_plot_svg(
        "Orthogonal curvature at the uniaxial bending limits",
        &[
            ("at the positive limit".to_string(), bending(|r| r.positive_orthogonal)),
            ("at the negative limit".to_string(), bending(|r| r.negative_orthogonal)),
        ],
        report.bending_units,
    );
    vec![
        ("stretch_polar.svg".to_string(), stretch),
        ("bend_principal_polar.svg".to_string(), principal),
        ("bend_orthogonal_polar.svg".to_string(), orthogonal),
    ]
}

/// Several SVG documents side by side in one document (each keeps its own size).
pub fn side_by_side_svg(documents: &[String]) -> String {
    let size = |doc: &str, attribute: &str| -> f64 {
        let key = format!("{attribute}=\"");
        doc.find(&key)
            .and_then(|at| doc[at + key.len()..].split('"').next())
            .and_then(|value| value.parse().ok())
            .unwrap_or(0.0)
    };
    let width: f64 = documents.iter().map(|d| size(d, "width")).sum();
    let height = documents.iter().map(|d| size(d, "height")).fold(0.0, f64::max);
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {width} {height}\">\n"
    );
    let mut x = 0.0;
    for doc in documents {
        let body = doc
            .trim_start()
            .strip_prefix("<?xml")
            .map_or(doc.as_str(), |rest| rest.split_once("?>").map_or(rest, |(_, r)| r));
        // A nested <svg> is positioned by its x attribute.
        out.push_str(&body.trim_start().replacen("<svg ", &format!("<svg x=\"{x}\" "), 1));
        out.push('\n');
        x += size(doc, "width");
    }
    out.push_str("</svg>\n");
    out
}
