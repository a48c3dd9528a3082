//! An SVG canvas in pixels (y down): the shapes the drawings are made of, every group with its
//! `class` and `data-name`, the bounds of what was drawn (the view box), and labels placed
//! where they overlap no bar and no other label.

use std::fmt::Write;

/// How far labels keep from an obstacle's middle line, in pixels (half a bar's width).
pub(super) const CLEAR: f64 = 3.5;

/// Font size of labels, in pixels.
pub(super) const FONT: f64 = 12.0;

/// Escapes text for XML content and attribute values.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' => out.push('\u{fffd}'),
            c => out.push(c),
        }
    }
    out
}

/// A number as SVG writes it: two decimals, no `-0`.
fn n(v: f64) -> String {
    let r = (v * 100.0).round() / 100.0;
    if r == 0.0 {
        "0".to_string()
    } else {
        format!("{r}")
    }
}

/// A box [x0, y0, x1, y1].
pub(super) type Rect = [f64; 4];

/// The SVG being drawn.
#[derive(Debug, Default)]
pub(super) struct Canvas {
    out: String,
    lo: [f64; 2],
    hi: [f64; 2],
    any: bool,
    /// Segments labels must not cross (bars, links, arrows).
    obstacles: Vec<[[f64; 2]; 2]>,
    /// Boxes of the labels placed so far.
    labels: Vec<Rect>,
}

impl Canvas {
    /// Grows the bounds to hold `p`.
    pub(super) fn grow(&mut self, p: [f64; 2]) {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return;
        }
        if self.any {
            self.lo = [self.lo[0].min(p[0]), self.lo[1].min(p[1])];
            self.hi = [self.hi[0].max(p[0]), self.hi[1].max(p[1])];
        } else {
            (self.lo, self.hi, self.any) = (p, p, true);
        }
    }

    /// The bounds of everything drawn: [x0, y0, x1, y1].
    pub(super) fn bounds(&self) -> Rect {
        [self.lo[0], self.lo[1], self.hi[0], self.hi[1]]
    }

    /// A segment labels keep clear of.
    pub(super) fn obstacle(&mut self, a: [f64; 2], b: [f64; 2]) {
        self.obstacles.push([a, b]);
    }

    /// Opens a group.
    pub(super) fn open(&mut self, class: &str, name: &str) {
        let _ = write!(
            self.out,
            "<g class=\"{}\" data-name=\"{}\">",
            escape(class),
            escape(name)
        );
    }

    /// Opens a group moved by `by`.
    pub(super) fn open_at(&mut self, class: &str, name: &str, by: [f64; 2]) {
        let _ = write!(
            self.out,
            "<g class=\"{}\" data-name=\"{}\" transform=\"translate({} {})\">",
            escape(class),
            escape(name),
            n(by[0]),
            n(by[1])
        );
    }

    /// Draws another canvas into this one, moved by `by`, as a group.
    pub(super) fn embed(&mut self, other: Canvas, class: &str, name: &str, by: [f64; 2]) {
        self.open_at(class, name, by);
        self.out.push_str(&other.out);
        self.close();
        if other.any {
            self.grow([other.lo[0] + by[0], other.lo[1] + by[1]]);
            self.grow([other.hi[0] + by[0], other.hi[1] + by[1]]);
        }
    }

    /// Closes a group.
    pub(super) fn close(&mut self) {
        self.out.push_str("</g>\n");
    }

    /// A straight line.
    pub(super) fn line(&mut self, a: [f64; 2], b: [f64; 2], stroke: &str, width: f64) {
        self.grow(a);
        self.grow(b);
        let _ = write!(
            self.out,
            "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{stroke}\" stroke-width=\"{}\" stroke-linecap=\"round\"/>",
            n(a[0]), n(a[1]), n(b[0]), n(b[1]), n(width)
        );
    }

    /// A dashed line.
    pub(super) fn dashed(&mut self, a: [f64; 2], b: [f64; 2], stroke: &str, width: f64) {
        self.grow(a);
        self.grow(b);
        let _ = write!(
            self.out,
            "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{stroke}\" stroke-width=\"{}\" stroke-dasharray=\"6 4\"/>",
            n(a[0]), n(a[1]), n(b[0]), n(b[1]), n(width)
        );
    }

    /// An open polyline.
    pub(super) fn polyline(&mut self, pts: &[[f64; 2]], stroke: &str, width: f64) {
        for p in pts {
            self.grow(*p);
        }
        let _ = write!(
            self.out,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{stroke}\" stroke-width=\"{}\" stroke-linejoin=\"round\"/>",
            points(pts),
            n(width)
        );
    }

    /// A closed polygon.
    pub(super) fn polygon(&mut self, pts: &[[f64; 2]], fill: &str, stroke: &str, width: f64) {
        for p in pts {
            self.grow(*p);
        }
        let _ = write!(
            self.out,
            "<polygon points=\"{}\" fill=\"{fill}\" stroke=\"{stroke}\" stroke-width=\"{}\" stroke-linejoin=\"round\"/>",
            points(pts),
            n(width)
        );
    }

    /// A circle.
    pub(super) fn circle(&mut self, c: [f64; 2], r: f64, fill: &str, stroke: &str, width: f64) {
        self.grow([c[0] - r, c[1] - r]);
        self.grow([c[0] + r, c[1] + r]);
        let _ = write!(
            self.out,
            "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{fill}\" stroke=\"{stroke}\" stroke-width=\"{}\"/>",
            n(c[0]),
            n(c[1]),
            n(r),
            n(width)
        );
    }

    /// An arrow from `tail` to `tip`, its head at the tip.
    pub(super) fn arrow(&mut self, tail: [f64; 2], tip: [f64; 2], colour: &str, width: f64) {
        let d = [tip[0] - tail[0], tip[1] - tail[1]];
        let len = d[0].hypot(d[1]);
        if len == 0.0 {
            return;
        }
        let u = [d[0] / len, d[1] / len];
        let head = (3.5 * width + 5.0).min(0.6 * len);
        let base = [tip[0] - head * u[0], tip[1] - head * u[1]];
        let w = 0.45 * head;
        let left = [base[0] - w * u[1], base[1] + w * u[0]];
        let right = [base[0] + w * u[1], base[1] - w * u[0]];
        self.line(tail, base, colour, width);
        self.polygon(&[tip, left, right], colour, colour, 1.0);
        self.obstacle(tail, tip);
    }

    /// An arc of radius `r` about `c` from angle `a0` to `a1` (radians, counter-clockwise on
    /// the page as the model is, y up), with an arrow head at `a1` when `head`.
    pub(super) fn arc(&mut self, c: [f64; 2], r: f64, a0: f64, a1: f64, colour: &str, head: bool) {
        let steps = ((a1 - a0).abs() / 0.1).ceil().max(2.0) as usize;
        let at = |a: f64| [c[0] + r * a.cos(), c[1] - r * a.sin()];
        let pts: Vec<[f64; 2]> = (0..=steps)
            .map(|i| at(a0 + (a1 - a0) * i as f64 / steps as f64))
            .collect();
        self.polyline(&pts, colour, 1.5);
        if head {
            // the head along the tangent at a1, pointing the way the arc turns
            let s = (a1 - a0).signum();
            let tip = at(a1);
            let t = [-a1.sin() * s, -a1.cos() * s];
            let len = 9.0;
            let base = [tip[0] - len * t[0], tip[1] - len * t[1]];
            let w = 4.0;
            let left = [base[0] - w * t[1], base[1] + w * t[0]];
            let right = [base[0] + w * t[1], base[1] - w * t[0]];
            self.polygon(&[tip, left, right], colour, colour, 1.0);
        }
    }

    /// Text whose box is `rect` (font size [`FONT`]).
    fn text_at(&mut self, rect: Rect, text: &str, colour: &str) {
        for c in [[rect[0], rect[1]], [rect[2], rect[3]]] {
            self.grow(c);
        }
        let _ = write!(
            self.out,
            "<text x=\"{}\" y=\"{}\" font-family=\"sans-serif\" font-size=\"{}\" fill=\"{colour}\">{}</text>",
            n(rect[0]),
            n(rect[3] - 0.25 * FONT),
            n(FONT),
            escape(text)
        );
    }

    /// A label near `anchor`: of the places around it (right, above, left, below, and the
    /// corners, at distance `gap`), the first whose box crosses no obstacle and no label, else
    /// the one that crosses fewest.
    pub(super) fn label(&mut self, anchor: [f64; 2], gap: f64, text: &str, colour: &str) -> Rect {
        let w = text_width(text);
        let h = FONT * 1.2;
        let mut best = (usize::MAX, [0.0; 4]);
        'rings: for gap in [gap, gap + 14.0, gap + 30.0, gap + 50.0, gap + 75.0] {
            for c in ring(anchor, gap, w, h) {
                let hits = self.overlaps(c);
                if hits < best.0 {
                    best = (hits, c);
                }
                if hits == 0 {
                    break 'rings;
                }
            }
        }
        self.labels.push(best.1);
        self.text_at(best.1, text, colour);
        best.1
    }

    /// A line of text with its top-left corner at `at`, where nothing else is placed.
    pub(super) fn note(&mut self, at: [f64; 2], text: &str, colour: &str) {
        let rect = [at[0], at[1], at[0] + text_width(text), at[1] + FONT * 1.2];
        self.text_at(rect, text, colour);
    }

    /// How many obstacles and labels the box crosses.
    pub(super) fn overlaps(&self, r: Rect) -> usize {
        // a bar is drawn 7 px wide: keep clear of its edges, not only of its middle line
        let grown = [r[0] - CLEAR, r[1] - CLEAR, r[2] + CLEAR, r[3] + CLEAR];
        self.obstacles
            .iter()
            .filter(|s| segment_hits_rect(s[0], s[1], grown))
            .count()
            + self.labels.iter().filter(|l| rects_overlap(**l, r)).count()
    }

    /// The SVG document: the view box is the bounds grown by `margin`.
    pub(super) fn finish(self, margin: f64, attrs: &str) -> (String, Rect) {
        let [x0, y0, x1, y1] = self.bounds();
        let vb = [
            x0 - margin,
            y0 - margin,
            x1 - x0 + 2.0 * margin,
            y1 - y0 + 2.0 * margin,
        ];
        let svg = format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"{} {} {w} {h}\"{attrs}>\n<rect class=\"background\" x=\"{}\" y=\"{}\" width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n{}</svg>\n",
            n(vb[0]),
            n(vb[1]),
            n(vb[0]),
            n(vb[1]),
            self.out,
            w = n(vb[2]),
            h = n(vb[3]),
        );
        (svg, vb)
    }
}

/// The places for a label of size w × h around `anchor` at distance `gap`: right, above,
/// left, below, then the corners.
fn ring(anchor: [f64; 2], gap: f64, w: f64, h: f64) -> [Rect; 8] {
    let (x, y) = (anchor[0], anchor[1]);
    [
        [x + gap, y - h / 2.0, x + gap + w, y + h / 2.0],
        [x - w / 2.0, y - gap - h, x + w / 2.0, y - gap],
        [x - gap - w, y - h / 2.0, x - gap, y + h / 2.0],
        [x - w / 2.0, y + gap, x + w / 2.0, y + gap + h],
        [x + gap, y - gap - h, x + gap + w, y - gap],
        [x - gap - w, y - gap - h, x - gap, y - gap],
        [x + gap, y + gap, x + gap + w, y + gap + h],
        [x - gap - w, y + gap, x - gap, y + gap + h],
    ]
}

/// Estimated width of a label in pixels (sans-serif at [`FONT`]).
pub(super) fn text_width(s: &str) -> f64 {
    0.6 * FONT * s.chars().count() as f64
}

fn points(pts: &[[f64; 2]]) -> String {
    let v: Vec<String> = pts
        .iter()
        .map(|p| format!("{},{}", n(p[0]), n(p[1])))
        .collect();
    v.join(" ")
}

fn rects_overlap(a: Rect, b: Rect) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// Whether segment ab crosses or lies in rectangle r (Liang–Barsky clipping).
pub(super) fn segment_hits_rect(a: [f64; 2], b: [f64; 2], r: Rect) -> bool {
    let d = [b[0] - a[0], b[1] - a[1]];
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-d[0], a[0] - r[0]),
        (d[0], r[2] - a[0]),
        (-d[1], a[1] - r[1]),
        (d[1], r[3] - a[1]),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_and_boxes() {
        let r = [0.0, 0.0, 10.0, 10.0];
        assert!(segment_hits_rect([-5.0, 5.0], [15.0, 5.0], r));
        assert!(segment_hits_rect([2.0, 2.0], [3.0, 3.0], r));
        assert!(!segment_hits_rect([-5.0, -1.0], [15.0, -1.0], r));
        assert!(!segment_hits_rect([11.0, 0.0], [20.0, 10.0], r));
    }

    #[test]
    fn a_label_avoids_a_bar() {
        let mut c = Canvas::default();
        // a bar along the right of the anchor: the label goes elsewhere
        c.obstacle([0.0, 0.0], [200.0, 0.0]);
        let r = c.label([0.0, 0.0], 6.0, "F = 100", "black");
        assert_eq!(
            c.obstacles
                .iter()
                .filter(|s| segment_hits_rect(s[0], s[1], r))
                .count(),
            0
        );
        assert!(escape("<a & \"b\">").contains("&lt;a &amp; &quot;b&quot;&gt;"));
    }
}
