//! Polar plots of directional limits, like the paper's Fig. 6 (b–d).

use super::svg::{colour, document_start, escape, nice_step, px, tick_label, ticks};
use std::f64::consts::PI;
use std::fmt::Write as _;

const WIDTH: f64 = 960.0;
const HEIGHT: f64 = 580.0;
const CENTRE: (f64, f64) = (290.0, 310.0);
const RADIUS: f64 = 220.0;

/// Screen position of a point at direction `theta` (radians, counter-clockwise from
/// +x, which points right) and radius `r` in pixels.
fn screen(theta: f64, r: f64) -> (f64, f64) {
    (CENTRE.0 + r * theta.cos(), CENTRE.1 - r * theta.sin())
}

/// The samples of one series over the full turn: each (θ, v) on [0, π) also at θ + π
/// (a uniaxial limit is the same for d and −d), sorted by angle.
fn full_turn(samples: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut all: Vec<(f64, f64)> = samples.iter().flat_map(|&(t, v)| [(t, v), (t + PI, v)]).collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    all
}

/// Path data for the parts of a closed polar curve with one sign (`negative` or
/// not), drawn at radius |v|·`scale`. A part ends where the curve changes sign,
/// which is where its radius passes through zero: the centre.
fn signed_path(curve: &[(f64, f64)], negative: bool, scale: f64) -> String {
    let has_sign = |v: f64| (v < 0.0) == negative;
    let point = |(t, v): (f64, f64)| {
        let (x, y) = screen(t, v.abs() * scale);
        format!("{} {}", px(x), px(y))
    };
    let n = curve.len();
    let Some(start) = (0..n).find(|&i| has_sign(curve[i].1) != has_sign(curve[(i + n - 1) % n].1)) else {
        // One sign throughout: a single closed loop, or nothing.
        if curve.is_empty() || !has_sign(curve[0].1) {
            return String::new();
        }
        let corners: Vec<String> = curve.iter().map(|&p| point(p)).collect();
        return format!("M {} Z", corners.join(" L "));
    };
    let centre = format!("{} {}", px(CENTRE.0), px(CENTRE.1));
    let mut data = String::new();
    let mut open = false;
    for k in 0..n {
        let sample = curve[(start + k) % n];
        if has_sign(sample.1) {
            if !open {
                let _ = write!(data, "M {centre} ");
            }
            let _ = write!(data, "L {} ", point(sample));
            open = true;
        } else if open {
            let _ = write!(data, "L {centre} ");
            open = false;
        }
    }
    if open {
        let _ = write!(data, "L {centre}");
    }
    data.trim_end().to_string()
}

fn grid(out: &mut String, outer: f64, step: f64, unit: &str) {
    let rings = ticks(step, outer, step);
    for value in &rings {
        let r = value / outer * RADIUS;
        let _ = writeln!(
            out,
            "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"none\" stroke=\"#cccccc\" stroke-width=\"1\"/>",
            px(CENTRE.0),
            px(CENTRE.1),
            px(r)
        );
    }
    for k in 0..12 {
        let theta = k as f64 * PI / 6.0;
        let (x, y) = screen(theta, RADIUS);
        let _ = writeln!(
            out,
            "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#dddddd\" stroke-width=\"1\"/>",
            px(CENTRE.0),
            px(CENTRE.1),
            px(x),
            px(y)
        );
        let (lx, ly) = screen(theta, RADIUS + 20.0);
        let _ = writeln!(
            out,
            "<text x=\"{}\" y=\"{}\" font-size=\"13\" text-anchor=\"middle\" dominant-baseline=\"middle\" \
             fill=\"#444444\">{}°</text>",
            px(lx),
            px(ly),
            30 * k
        );
    }
    // Ring labels along the 75° spoke, between the 60° and 90° spokes.
    for value in &rings {
        let (x, y) = screen(75f64.to_radians(), value / outer * RADIUS);
        let _ = writeln!(
            out,
            "<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"middle\" fill=\"#666666\" \
             stroke=\"white\" stroke-width=\"3\" paint-order=\"stroke\">{}</text>",
            px(x),
            px(y),
            tick_label(*value, step)
        );
    }
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"{}\" font-size=\"12\" text-anchor=\"middle\" fill=\"#444444\">radius: |value| in {}</text>",
        px(CENTRE.0),
        px(HEIGHT - 12.0),
        escape(unit)
    );
}

fn legend_entry(out: &mut String, row: usize, colour: &str, dashed: bool, text: &str) {
    let y = 90.0 + 26.0 * row as f64;
    let dash = if dashed { " stroke-dasharray=\"7 4\"" } else { "" };
    let _ = writeln!(
        out,
        "<line x1=\"570\" y1=\"{y}\" x2=\"605\" y2=\"{y}\" stroke=\"{colour}\" stroke-width=\"2.5\"{dash}/>\n\
         <text x=\"615\" y=\"{}\" font-size=\"13\" fill=\"#222222\">{}</text>",
        y + 4.5,
        escape(text)
    );
}

/// An SVG polar plot of directional data over [0, 2π): each series is (label,
/// samples (θ radians in [0, π), value in `unit`)), mirrored to [π, 2π) since a
/// uniaxial limit is the same in directions d and −d. Rings are labelled in `unit`,
/// directions every 30° (0° points right, angles counter-clockwise). Negative values
/// are drawn at their magnitude with a dashed line, as the legend says. Each series
/// gives one `<path>` per sign it takes.
pub fn polar_plot_svg(title: &str, series: &[(String, Vec<(f64, f64)>)], unit: &str) -> String {
    let largest =
        series.iter().flat_map(|(_, s)| s.iter().map(|p| p.1.abs())).filter(|v| v.is_finite()).fold(0.0, f64::max);
    let step = if largest > 0.0 { nice_step(largest, 4) } else { 0.25 };
    let outer = if largest > 0.0 { (largest / step - 1e-9).ceil() * step } else { 1.0 };
    let scale = RADIUS / outer;
    let mut out = document_start(WIDTH, HEIGHT);
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"34\" font-size=\"18\" font-weight=\"bold\" text-anchor=\"middle\">{}</text>",
        WIDTH / 2.0,
        escape(title)
    );
    grid(&mut out, outer, step, unit);
    let mut legend_row = 0;
    for (index, (label, samples)) in series.iter().enumerate() {
        let finite: Vec<(f64, f64)> = samples.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
        let curve = full_turn(&finite);
        let colour = colour(index);
        for negative in [false, true] {
            let data = signed_path(&curve, negative, scale);
            if data.is_empty() {
                continue;
            }
            let dash = if negative { " stroke-dasharray=\"7 4\"" } else { "" };
            let _ = writeln!(
                out,
                "<path class=\"series\" d=\"{data}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"2.5\" \
                 stroke-linejoin=\"round\"{dash}><title>{}</title></path>",
                escape(label)
            );
            let text = if negative { format!("{label} (negative: |value|, dashed)") } else { label.clone() };
            legend_entry(&mut out, legend_row, colour, negative, &text);
            legend_row += 1;
        }
        if finite.is_empty() {
            legend_entry(&mut out, legend_row, colour, false, &format!("{label} (no data)"));
            legend_row += 1;
        }
    }
    out.push_str("</svg>\n");
    out
}
