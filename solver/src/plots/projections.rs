//! Projections of a strain-space boundary onto its coordinate planes, like the
//! paper's Fig. 4.

use super::svg::{document_start, escape, nice_step, px, tick_label, ticks};
use crate::boundary::{BoundaryMesh, StrainSpace};
use std::fmt::Write as _;

const PANEL_WIDTH: f64 = 400.0;
const PLOT_SIZE: f64 = 300.0;
const PLOT_LEFT: f64 = 75.0;
const PLOT_TOP: f64 = 80.0;
const HEIGHT: f64 = 450.0;

/// The coordinate planes shown, as (horizontal axis, vertical axis).
const PLANES: [(usize, usize); 3] = [(0, 1), (0, 2), (1, 2)];

/// A linear map from data values on one axis to pixels.
struct Axis {
    low: f64,
    high: f64,
    step: f64,
    pixel_low: f64,
    pixel_high: f64,
}

impl Axis {
    /// The padded range of `values` and 0 (the rest state), with nice ticks.
    fn fit(values: impl Iterator<Item = f64>, pixel_low: f64, pixel_high: f64) -> Axis {
        let (low, high) = values.fold((0.0f64, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
        let span = if high > low { high - low } else { 1.0 };
        let (low, high) = (low - 0.06 * span, high + 0.06 * span);
        Axis { low, high, step: nice_step(high - low, 5), pixel_low, pixel_high }
    }

    fn pixel(&self, value: f64) -> f64 {
        self.pixel_low + (value - self.low) / (self.high - self.low) * (self.pixel_high - self.pixel_low)
    }
}

fn panel(out: &mut String, mesh: &BoundaryMesh, left: f64, (u, v): (usize, usize)) {
    let coordinates = || mesh.vertices.iter().chain(&mesh.points);
    let x_axis = Axis::fit(coordinates().map(|p| p[u]), left + PLOT_LEFT, left + PLOT_LEFT + PLOT_SIZE);
    let y_axis = Axis::fit(coordinates().map(|p| p[v]), PLOT_TOP + PLOT_SIZE, PLOT_TOP);
    let (x0, x1, y0, y1) = (x_axis.pixel_low, x_axis.pixel_high, y_axis.pixel_high, y_axis.pixel_low);
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"{}\" font-size=\"15\" font-weight=\"bold\" text-anchor=\"middle\">{} – {}</text>",
        px(0.5 * (x0 + x1)),
        px(PLOT_TOP - 14.0),
        escape(&mesh.axes[u]),
        escape(&mesh.axes[v])
    );
    let _ = writeln!(
        out,
        "<rect x=\"{}\" y=\"{}\" width=\"{PLOT_SIZE}\" height=\"{PLOT_SIZE}\" fill=\"none\" stroke=\"#333333\"/>",
        px(x0),
        px(y0)
    );
    for tick in ticks(x_axis.low, x_axis.high, x_axis.step) {
        let x = px(x_axis.pixel(tick));
        let _ = writeln!(
            out,
            "<line x1=\"{x}\" y1=\"{}\" x2=\"{x}\" y2=\"{}\" stroke=\"#333333\"/>\n\
             <text x=\"{x}\" y=\"{}\" font-size=\"11\" text-anchor=\"middle\">{}</text>",
            px(y1),
            px(y1 + 5.0),
            px(y1 + 18.0),
            tick_label(tick, x_axis.step)
        );
    }
    for tick in ticks(y_axis.low, y_axis.high, y_axis.step) {
        let y = px(y_axis.pixel(tick));
        let _ = writeln!(
            out,
            "<line x1=\"{}\" y1=\"{y}\" x2=\"{}\" y2=\"{y}\" stroke=\"#333333\"/>\n\
             <text x=\"{}\" y=\"{y}\" font-size=\"11\" text-anchor=\"end\" dominant-baseline=\"middle\">{}</text>",
            px(x0 - 5.0),
            px(x0),
            px(x0 - 8.0),
            tick_label(tick, y_axis.step)
        );
    }
    // Zero lines through the rest state.
    let (zx, zy) = (px(x_axis.pixel(0.0)), px(y_axis.pixel(0.0)));
    let _ = writeln!(
        out,
        "<line x1=\"{zx}\" y1=\"{}\" x2=\"{zx}\" y2=\"{}\" stroke=\"#999999\" stroke-dasharray=\"4 3\"/>\n\
         <line x1=\"{}\" y1=\"{zy}\" x2=\"{}\" y2=\"{zy}\" stroke=\"#999999\" stroke-dasharray=\"4 3\"/>",
        px(y0),
        px(y1),
        px(x0),
        px(x1)
    );
    let mut shadow = String::new();
    for t in &mesh.triangles {
        let mut corners = t.map(|i| (x_axis.pixel(mesh.vertices[i][u]), y_axis.pixel(mesh.vertices[i][v])));
        // Front and back faces project with opposite turning; give all the same
        // so the nonzero fill rule fills the whole shadow instead of cancelling.
        let [a, b, c] = corners;
        if (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0) < 0.0 {
            corners.swap(1, 2);
        }
        let corners: Vec<String> = corners.iter().map(|(x, y)| format!("{} {}", px(*x), px(*y))).collect();
        let _ = write!(shadow, "M {} Z ", corners.join(" L "));
    }
    let _ = writeln!(
        out,
        "<path class=\"projection\" d=\"{}\" fill=\"#1f77b4\" fill-opacity=\"0.25\" stroke=\"#1f77b4\" \
         stroke-opacity=\"0.35\" stroke-width=\"0.4\" stroke-linejoin=\"round\"/>",
        shadow.trim_end()
    );
    for p in &mesh.points {
        let _ = writeln!(
            out,
            "<circle cx=\"{}\" cy=\"{}\" r=\"1.6\" fill=\"#d62728\"/>",
            px(x_axis.pixel(p[u])),
            px(y_axis.pixel(p[v]))
        );
    }
    let unit = escape(&mesh.units);
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"{}\" font-size=\"13\" text-anchor=\"middle\">{} ({unit})</text>\n\
         <text x=\"{}\" y=\"{}\" font-size=\"13\" text-anchor=\"middle\" transform=\"rotate(-90 {} {})\">{} ({unit})</text>",
        px(0.5 * (x0 + x1)),
        px(y1 + 40.0),
        escape(&mesh.axes[u]),
        px(x0 - 55.0),
        px(0.5 * (y0 + y1)),
        px(x0 - 55.0),
        px(0.5 * (y0 + y1)),
        escape(&mesh.axes[v])
    );
}

/// An SVG of the boundary projected onto its three coordinate planes (xy, xz, yz of
/// the space's axes), like the paper's Fig. 4: one panel each with axes, ticks and
/// labels in the space's units, the projected triangles filled semi-transparently,
/// the sample points as red dots, and dashed lines through the rest state.
pub fn projections_svg(mesh: &BoundaryMesh) -> String {
    let width = PANEL_WIDTH * PLANES.len() as f64;
    let mut out = document_start(width, HEIGHT);
    let space = match mesh.space {
        StrainSpace::Stretch => "In-plane (Green strain)",
        StrainSpace::Bend => "Bending (curvature)",
    };
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"30\" font-size=\"18\" font-weight=\"bold\" text-anchor=\"middle\">{space} boundary: \
         {} vertices, {} triangles, {} sample points</text>",
        width / 2.0,
        mesh.vertices.len(),
        mesh.triangles.len(),
        mesh.points.len()
    );
    for (k, &plane) in PLANES.iter().enumerate() {
        panel(&mut out, mesh, PANEL_WIDTH * k as f64, plane);
    }
    out.push_str("</svg>\n");
    out
}
