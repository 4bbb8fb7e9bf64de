//! The benchmark's time-against-error chart (docs/PERFORMANCE.md), drawn into an RGBA
//! buffer with the HUD's bitmap font (src/app/font.rs): axes, one labelled point
//! per variant, the Pareto front joined and ringed. Plain code, no GL.

use crate::app::font;
use crate::tools::plot::Canvas;

pub const WIDTH: u32 = 960;
pub const HEIGHT: u32 = 600;
/// Plot area margins, in pixels.
const LEFT: i32 = 70;
const RIGHT: i32 = 150;
const TOP: i32 = 40;
const BOTTOM: i32 = 50;

const WHITE: [u8; 3] = [255, 255, 255];
const AXIS: [u8; 3] = [40, 40, 40];
const GRID: [u8; 3] = [225, 225, 225];
const POINT: [u8; 3] = [70, 110, 200];
const FRONT: [u8; 3] = [210, 60, 40];

/// One variant on the chart: cost as a ratio to the floor, error in LSB.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    pub label: String,
    pub cost: f64,
    pub error_lsb: f64,
}

/// Which points no other point beats on both cost and error (ties kept).
pub fn pareto_front(points: &[Point]) -> Vec<bool> {
    points
        .iter()
        .map(|p| {
            !points.iter().any(|q| {
                q.cost <= p.cost
                    && q.error_lsb <= p.error_lsb
                    && (q.cost < p.cost || q.error_lsb < p.error_lsb)
            })
        })
        .collect()
}

/// The error axis is log-scaled (0 LSB at the bottom): the shortcuts' errors
/// span a fraction of an LSB to tens of LSB.
fn error_axis(e: f64) -> f64 {
    (1.0 + e.max(0.0)).log10()
}

/// A label's height on the chart with a pixel's gap (the font's 7 rows),
/// how far it sits from its point, and the vertical step between the
/// places tried for it.
const LABEL_H: i32 = font::GLYPH_H as i32 + 2;
const LABEL_GAP: i32 = 11;
const LABEL_STEP: i32 = 12;
/// How many steps above and below its point a label may move.
const LABEL_TRIES: i32 = 5;
/// Half the side of the box a point's marker (disc and ring) covers.
const MARKER: i32 = 9;

/// Each label's top-left corner: beside its point (`anchors`), at the
/// first place, right of it then left, on its row then a step further up
/// or down each time, whose box (`widths` wide) overlaps no label placed
/// before it and no point's marker and lies inside `area` (left, top,
/// right, bottom); where none is free, the first place.
fn place_labels(anchors: &[(i32, i32)], widths: &[i32], area: [i32; 4]) -> Vec<(i32, i32)> {
    let overlaps = |a: [i32; 4], b: [i32; 4]| {
        a[0] < b[0] + b[2] && b[0] < a[0] + a[2] && a[1] < b[1] + b[3] && b[1] < a[1] + a[3]
    };
    let markers: Vec<[i32; 4]> = anchors
        .iter()
        .map(|&(x, y)| [x - MARKER, y - MARKER, 2 * MARKER, 2 * MARKER])
        .collect();
    let mut placed: Vec<[i32; 4]> = Vec::new();
    let mut out = Vec::new();
    for (&(x, y), &w) in anchors.iter().zip(widths) {
        let mut tries = Vec::new();
        for k in 0..=LABEL_TRIES {
            for dy in if k == 0 { vec![0] } else { vec![-k, k] } {
                let top = y - LABEL_H / 2 + dy * LABEL_STEP;
                tries.push((x + LABEL_GAP, top));
                tries.push((x - LABEL_GAP - w, top));
            }
        }
        let free = |&&(lx, ly): &&(i32, i32)| {
            let r = [lx, ly, w, LABEL_H];
            let inside =
                lx >= area[0] && ly >= area[1] && lx + w <= area[2] && ly + LABEL_H <= area[3];
            inside && !placed.iter().chain(&markers).any(|&o| overlaps(r, o))
        };
        let at = *tries.iter().find(free).unwrap_or(&tries[0]);
        placed.push([at.0, at.1, w, LABEL_H]);
        out.push(at);
    }
    out
}

/// The chart as RGB8, rows top-down, `WIDTH` x `HEIGHT`.
/// Tick steps on the cost axis, finest first, and the most ticks drawn.
const TICK_STEPS: [f64; 6] = [0.5, 1.0, 2.0, 5.0, 10.0, 20.0];
const MAX_TICKS: f64 = 16.0;

pub fn render(title: &str, x_label: &str, points: &[Point]) -> Vec<u8> {
    let atlas = font::atlas();
    let mut c = Canvas::new(WIDTH, HEIGHT, WHITE);
    let (x0, x1) = (LEFT, WIDTH as i32 - RIGHT);
    let (y0, y1) = (HEIGHT as i32 - BOTTOM, TOP);
    let max_cost = points.iter().map(|p| p.cost).fold(1.0f64, f64::max) * 1.05;
    let max_err = points
        .iter()
        .map(|p| error_axis(p.error_lsb))
        .fold(error_axis(10.0), f64::max)
        * 1.05;
    let px = |cost: f64| x0 + ((cost / max_cost) * (x1 - x0) as f64).round() as i32;
    let py = |e: f64| y0 - ((error_axis(e) / max_err) * (y0 - y1) as f64).round() as i32;

    // Grid and ticks: a round step of the floor across (0.5 up to a few
    // times the floor; coarser for the slow techniques, so that labels
    // never overlap), decades of LSB up.
    let step = TICK_STEPS
        .into_iter()
        .find(|s| max_cost / s <= MAX_TICKS)
        .unwrap_or(TICK_STEPS[TICK_STEPS.len() - 1]);
    let mut tick = 0.0;
    while tick <= max_cost {
        let x = px(tick);
        c.line((x, y0), (x, y1), GRID);
        c.text(&atlas, x - 8, y0 + 6, &format!("{tick:.1}"), AXIS);
        tick += step;
    }
    for e in [0.0, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0] {
        if error_axis(e) <= max_err {
            let y = py(e);
            c.line((x0, y), (x1, y), GRID);
            c.text(&atlas, x0 - 36, y - 3, &format!("{e}"), AXIS);
        }
    }
    c.line((x0, y0), (x1, y0), AXIS);
    c.line((x0, y0), (x0, y1), AXIS);
    c.text(&atlas, x0, 14, title, AXIS);
    c.text(&atlas, (x0 + x1) / 2 - 100, y0 + 26, x_label, AXIS);
    c.text(&atlas, 6, y1 - 16, "RMSE, LSB (LOG)", AXIS);

    let front = pareto_front(points);
    let mut on_front: Vec<&Point> = points
        .iter()
        .zip(&front)
        .filter(|(_, f)| **f)
        .map(|(p, _)| p)
        .collect();
    on_front.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    for w in on_front.windows(2) {
        let a = (px(w[0].cost), py(w[0].error_lsb));
        let b = (px(w[1].cost), py(w[1].error_lsb));
        c.line(a, (b.0, a.1), FRONT);
        c.line((b.0, a.1), b, FRONT);
    }
    let anchors: Vec<(i32, i32)> = points
        .iter()
        .map(|p| (px(p.cost), py(p.error_lsb)))
        .collect();
    let widths: Vec<i32> = points
        .iter()
        .map(|p| Canvas::text_width(&p.label))
        .collect();
    // Labels may run into the right margin, not over the axes' numbers.
    let places = place_labels(
        &anchors,
        &widths,
        [x0 + 1, y1 - LABEL_H, WIDTH as i32 - 2, y0 - 1],
    );
    for (((p, f), &(x, y)), &(lx, ly)) in points.iter().zip(&front).zip(&anchors).zip(&places) {
        let ink = if *f { FRONT } else { AXIS };
        c.disc(x, y, 3, if *f { FRONT } else { POINT });
        if *f {
            c.ring(x, y, 7, FRONT);
        }
        // A label moved off its point's row is tied to it by a line.
        let mid = ly + LABEL_H / 2;
        if (mid - y).abs() > LABEL_STEP {
            let edge = if lx > x {
                lx - 2
            } else {
                lx + Canvas::text_width(&p.label) + 2
            };
            c.line((x, y), (edge, mid), ink);
        }
        c.text(&atlas, lx, ly, &p.label, ink);
    }
    c.text(&atlas, x1 + 10, y1 + 10, "RED: PARETO FRONT", FRONT);
    c.rgb
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(label: &str, cost: f64, e: f64) -> Point {
        Point {
            label: label.into(),
            cost,
            error_lsb: e,
        }
    }

    #[test]
    fn the_front_keeps_what_nothing_beats() {
        let pts = [
            p("a", 1.0, 10.0),
            p("b", 2.0, 0.0),
            p("c", 2.5, 1.0),
            p("d", 1.5, 5.0),
        ];
        assert_eq!(pareto_front(&pts), vec![true, true, false, true]);
    }

    #[test]
    fn labels_of_crowded_points_do_not_overlap() {
        // Four points within a few pixels, as preintegrated, kelemen and
        // translucent fall on the diffusion chart.
        let anchors = [(300, 200), (303, 201), (306, 200), (312, 202), (330, 215)];
        let widths = [110, 50, 120, 70, 40];
        let area = [0, 0, 960, 600];
        let at = place_labels(&anchors, &widths, area);
        let boxes: Vec<[i32; 4]> = at
            .iter()
            .zip(widths)
            .map(|(&(x, y), w)| [x, y, w, LABEL_H])
            .collect();
        for (i, a) in boxes.iter().enumerate() {
            for b in &boxes[i + 1..] {
                let apart = a[0] + a[2] <= b[0]
                    || b[0] + b[2] <= a[0]
                    || a[1] + a[3] <= b[1]
                    || b[1] + b[3] <= a[1];
                assert!(apart, "{a:?} overlaps {b:?}");
            }
        }
        // A lone point keeps its label on its own row, to its right.
        let lone = place_labels(&[(100, 100)], &[30], area);
        assert_eq!(lone, vec![(100 + LABEL_GAP, 100 - LABEL_H / 2)]);
        // One on the bottom axis keeps its label above the axis.
        let low = place_labels(&[(100, 500)], &[30], [0, 0, 960, 500]);
        assert!(low[0].1 + LABEL_H <= 500, "{low:?}");
    }

    #[test]
    fn renders_the_right_size_with_ink() {
        let rgb = render("T", "X", &[p("a", 1.0, 1.0), p("b", 3.0, 0.0)]);
        assert_eq!(rgb.len(), (WIDTH * HEIGHT * 3) as usize);
        assert!(rgb.chunks(3).any(|c| c == FRONT));
    }
}
