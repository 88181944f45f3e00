//! Small helpers for writing SVG text: escaping, numbers, ticks, colours.

/// Colours for successive series (colour-blind-friendly "Tableau 10" order).
pub(super) const PALETTE: [&str; 6] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"];

/// The colour of series `index`.
pub(super) fn colour(index: usize) -> &'static str {
    PALETTE[index % PALETTE.len()]
}

/// Text made safe for XML character data and attribute values.
pub(super) fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            _ => out.push(c),
        }
    }
    out
}

/// A "nice" step (1, 2 or 5 times a power of ten) nearest to `span / target`.
pub(super) fn nice_step(span: f64, target: usize) -> f64 {
    let raw = span / target.max(1) as f64;
    let power = 10f64.powf(raw.log10().floor());
    let mantissa = raw / power;
    let nice = if mantissa < 1.5 {
        1.0
    } else if mantissa < 3.0 {
        2.0
    } else if mantissa < 7.0 {
        5.0
    } else {
        10.0
    };
    nice * power
}

/// Multiples of `step` within [low, high] (inclusive up to rounding).
pub(super) fn ticks(low: f64, high: f64, step: f64) -> Vec<f64> {
    let first = (low / step - 1e-9).ceil() as i64;
    let last = (high / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A tick label with as many decimals as the step needs (no "-0").
pub(super) fn tick_label(value: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let text = format!("{value:.decimals$}");
    if text.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

/// A coordinate with two decimals, enough for screen pixels.
pub(super) fn px(value: f64) -> String {
    format!("{value:.2}")
}

/// The SVG document opening with a white background.
pub(super) fn document_start(width: f64, height: f64) -> String {
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" \
         font-family=\"Helvetica, Arial, sans-serif\">\n<rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n",
        w = width,
        h = height
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_ticks_and_labels() {
        assert_eq!(nice_step(1.0, 4), 0.2);
        assert_eq!(nice_step(0.11, 5), 0.02);
        assert_eq!(nice_step(0.32, 4), 0.1);
        assert_eq!(nice_step(30.0, 4), 10.0);
        let t = ticks(-0.031, 0.05, 0.02);
        assert_eq!(t.len(), 4);
        assert!((t[0] + 0.02).abs() < 1e-15 && (t[3] - 0.04).abs() < 1e-15);
        assert_eq!(tick_label(0.04000000001, 0.02), "0.04");
        assert_eq!(tick_label(-1e-18, 0.02), "0.00");
        assert_eq!(tick_label(150.0, 50.0), "150");
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}
