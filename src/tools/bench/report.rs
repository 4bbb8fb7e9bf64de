//! The benchmark's numbers and what it writes: per-variant summaries, the
//! Markdown table, CSV, JSON, and the comparison with an earlier run. Plain
//! code, no GL.

use crate::app::stats::{summarize, Summary};
use crate::util::json::{self, Object, Value};

/// The default tolerance of `--baseline`, as a ratio to the floor. Measured
/// across three processes on the development machine (llvmpipe, 2 cores
/// shared with other jobs at a load of about 9; docs/PERFORMANCE.md,
/// "Noise"), GPU-timer ratios moved by 0.5 to 3.9 and interval ratios by
/// 0.3 to 1.2: no default is safe on a loaded machine. This one suits a
/// quiet runner; a CI job should measure its own and pass `--noise`.
pub const DEFAULT_NOISE_RATIO: f64 = 0.5;

/// One variant's measurements.
#[derive(Clone, Debug, Default)]
pub struct Samples {
    pub gpu_ms: Vec<f64>,
    pub cpu_ms: Vec<f64>,
    pub interval_ms: Vec<f64>,
    /// Per error pose: (sum of squared differences, channel count, max).
    pub errors: Vec<(f64, u64, u8)>,
}

#[derive(Clone, Debug)]
pub struct Row {
    pub name: String,
    pub what: String,
    pub gpu: Option<Summary>,
    pub cpu: Option<Summary>,
    pub interval: Option<Summary>,
    /// RMSE and max over the head's pixels of every error pose, in LSB.
    pub rmse_lsb: Option<f64>,
    pub max_lsb: Option<u8>,
    pub claim_rmse_lsb: Option<f64>,
    /// GPU median over the floor's GPU median, same run.
    pub ratio: Option<f64>,
    /// Frame interval median over the floor's.
    pub interval_ratio: Option<f64>,
}

/// Facts about the run, for the reports.
#[derive(Clone, Debug, Default)]
pub struct RunInfo {
    pub renderer: String,
    pub gl_version: String,
    pub width: u32,
    pub height: u32,
    pub frames_per_variant: usize,
    pub error_poses: usize,
    pub head: String,
    pub triangles: i32,
    pub lod_triangles: Option<i32>,
    /// Our own CPU work per frame without GL, p50 and p95 in ms
    /// (src/tools/bench/cpu.rs).
    pub own_work_ms: Option<(f64, f64)>,
}

/// The GPU timer tracks the work when the floor's GPU median is at least
/// this share of its frame-interval median: a GPU's timer reads the draw's
/// own time, a sizeable part of a frame without vsync, while llvmpipe's
/// reads 0.03 ms in a 9 ms frame (and, where a pass renders to a texture,
/// the wait for it instead), so its ratios to the floor run into the
/// thousands (docs/PERFORMANCE.md).
pub const TIMER_TRACKS_SHARE: f64 = 0.02;

/// Whether the timer queries measured the floor's work (see
/// [`TIMER_TRACKS_SHARE`]).
pub fn timer_tracks(samples: &[Samples], floor: usize) -> bool {
    let s = &samples[floor];
    match (summarize(&s.gpu_ms), summarize(&s.interval_ms)) {
        (Some(g), Some(i)) => g.p50 > 0.0 && g.p50 >= TIMER_TRACKS_SHARE * i.p50,
        _ => false,
    }
}

/// Pairs each variant's samples with the floor's to make the rows. Where
/// the timer does not track the work the GPU columns are left empty
/// (printed n/a) and the frame interval is the figure to quote.
pub fn rows(
    variants: &[(String, String, Option<f64>)],
    samples: &[Samples],
    floor: usize,
) -> Vec<Row> {
    let tracks = timer_tracks(samples, floor);
    let floor_gpu = summarize(&samples[floor].gpu_ms)
        .map(|s| s.p50)
        .filter(|_| tracks);
    let floor_int = summarize(&samples[floor].interval_ms).map(|s| s.p50);
    variants
        .iter()
        .zip(samples)
        .map(|((name, what, claim), s)| {
            let gpu = summarize(&s.gpu_ms).filter(|_| tracks);
            let interval = summarize(&s.interval_ms);
            let (sq, n, max) = s.errors.iter().fold((0.0, 0u64, 0u8), |a, e| {
                (a.0 + e.0, a.1 + e.1, a.2.max(e.2))
            });
            Row {
                name: name.clone(),
                what: what.clone(),
                gpu,
                cpu: summarize(&s.cpu_ms),
                interval,
                rmse_lsb: (!s.errors.is_empty()).then(|| (sq / n.max(1) as f64).sqrt()),
                max_lsb: (!s.errors.is_empty()).then_some(max),
                claim_rmse_lsb: *claim,
                ratio: gpu.zip(floor_gpu).map(|(g, f)| g.p50 / f),
                interval_ratio: interval.zip(floor_int).map(|(i, f)| i.p50 / f),
            }
        })
        .collect()
}

fn f(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".to_string(), |v| format!("{v:.digits$}"))
}

fn triple(s: Option<Summary>) -> String {
    s.map_or("n/a".to_string(), |s| {
        format!("{:.2} / {:.2} / {:.2}", s.p50, s.p95, s.max)
    })
}

pub fn markdown(info: &RunInfo, rows: &[Row]) -> String {
    let mut s = format!(
        "Renderer: {} ({}), {}x{}, {} timed frames per variant (interleaved), \
         error over the head's pixels at {} poses.\n\n",
        info.renderer,
        info.gl_version,
        info.width,
        info.height,
        info.frames_per_variant,
        info.error_poses
    );
    s.push_str(
        "| variant | GPU ms p50 / p95 / max | ratio to unlit | CPU submit ms p50 / p95 / max \
         | interval ms p50 / p95 / max | interval ratio | RMSE LSB | max LSB | what |\n",
    );
    s.push_str("|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.name,
            triple(r.gpu),
            f(r.ratio, 2),
            triple(r.cpu),
            triple(r.interval),
            f(r.interval_ratio, 2),
            f(r.rmse_lsb, 2),
            r.max_lsb.map_or("-".into(), |m| m.to_string()),
            r.what
        ));
    }
    s
}

pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "variant,gpu_p50_ms,gpu_p95_ms,gpu_max_ms,ratio,cpu_p50_ms,cpu_p95_ms,cpu_max_ms,\
         interval_p50_ms,interval_p95_ms,interval_max_ms,interval_ratio,rmse_lsb,max_lsb,claim_rmse_lsb\n",
    );
    let g = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.4}"));
    for r in rows {
        let parts = |s: Option<Summary>| {
            [
                g(s.map(|s| s.p50)),
                g(s.map(|s| s.p95)),
                g(s.map(|s| s.max)),
            ]
            .join(",")
        };
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{}\n",
            r.name,
            parts(r.gpu),
            g(r.ratio),
            parts(r.cpu),
            parts(r.interval),
            g(r.interval_ratio),
            g(r.rmse_lsb),
            r.max_lsb.map_or(String::new(), |m| m.to_string()),
            g(r.claim_rmse_lsb),
        ));
    }
    s
}

fn jnum(x: Option<f64>) -> String {
    json::optional(x, |v| json::number(v, 4))
}

fn jsum(s: Option<Summary>) -> String {
    json::optional(s, |s| {
        let mut o = Object::new();
        o.num("p50", s.p50, 4)
            .num("p95", s.p95, 4)
            .num("max", s.max, 4)
            .raw("count", s.count);
        o.finish()
    })
}

/// The run and one variant a line, so that a diff of two runs reads.
pub fn json(info: &RunInfo, rows: &[Row]) -> String {
    let variants: Vec<String> = rows
        .iter()
        .map(|r| {
            let mut o = Object::new();
            o.str("name", &r.name)
                .raw("ratio", jnum(r.ratio))
                .raw("interval_ratio", jnum(r.interval_ratio))
                .raw("gpu_ms", jsum(r.gpu))
                .raw("cpu_ms", jsum(r.cpu))
                .raw("interval_ms", jsum(r.interval))
                .raw("rmse_lsb", jnum(r.rmse_lsb))
                .raw("max_lsb", json::optional(r.max_lsb, |m| m.to_string()))
                .raw("claim_rmse_lsb", jnum(r.claim_rmse_lsb));
            o.finish()
        })
        .collect();
    let own_work = json::optional(info.own_work_ms, |(p50, p95)| {
        let mut o = Object::new();
        o.num("p50", p50, 5).num("p95", p95, 5);
        o.finish()
    });
    let mut o = Object::new();
    o.str("renderer", &info.renderer)
        .str("gl_version", &info.gl_version)
        .raw("size", json::array([info.width, info.height]))
        .raw("frames_per_variant", info.frames_per_variant)
        .raw("error_poses", info.error_poses)
        .str("head", &info.head)
        .raw("triangles", info.triangles)
        .raw(
            "lod_triangles",
            json::optional(info.lod_triangles, |t| t.to_string()),
        )
        .raw("cpu_own_work_ms", own_work)
        .raw("variants", format!("[\n{}\n]", variants.join(",\n")));
    o.finish() + "\n"
}

/// (name, frame-interval ratio) of each variant of a JSON this module
/// wrote. The interval, not the GPU timer: on llvmpipe the timer query
/// leaves out vertex work and did not track the work under load
/// (docs/PERFORMANCE.md), so a baseline on it would flag noise.
pub fn parse_ratios(text: &str) -> Result<Vec<(String, Option<f64>)>, String> {
    let v = json::parse(text.as_bytes()).map_err(|e| e.to_string())?;
    let variants = v
        .get("variants")
        .and_then(Value::as_array)
        .ok_or("no \"variants\" list: not a bench.json")?;
    Ok(variants
        .iter()
        .filter_map(|r| {
            let name = r.get("name")?.as_str()?.to_string();
            Some((name, r.get("interval_ratio").and_then(Value::as_f64)))
        })
        .collect())
}

/// Variants whose frame-interval ratio to the floor grew by more than
/// `noise` since the baseline: one line each.
pub fn regressions(rows: &[Row], baseline: &[(String, Option<f64>)], noise: f64) -> Vec<String> {
    rows.iter()
        .filter_map(|r| {
            let now = r.interval_ratio?;
            let (_, was) = baseline.iter().find(|(n, _)| *n == r.name)?;
            let was = (*was)?;
            (now - was > noise).then(|| {
                format!(
                    "{}: ratio {now:.2}, was {was:.2} (+{:.2} > noise {noise:.2})",
                    r.name,
                    now - was
                )
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn samples(gpu: f64) -> Samples {
        Samples {
            gpu_ms: vec![gpu; 5],
            cpu_ms: vec![0.05; 5],
            interval_ms: vec![gpu + 1.0; 5],
            errors: vec![(4.0, 4, 2)],
        }
    }

    #[test]
    fn ratios_json_round_trip_and_regressions() {
        let v = vec![
            ("unlit".to_string(), "floor".to_string(), None),
            ("paper".to_string(), "exact \"x\"".to_string(), Some(0.0)),
        ];
        let rows = rows(&v, &[samples(2.0), samples(7.0)], 0);
        assert_eq!(rows[1].ratio, Some(3.5));
        assert_eq!(rows[1].rmse_lsb, Some(1.0));
        let info = RunInfo::default();
        let parsed = parse_ratios(&json(&info, &rows)).unwrap();
        assert!(parse_ratios("{}").is_err());
        // Intervals are the GPU times + 1 ms: 8 / 3, written to 4 decimals.
        assert_eq!(parsed[1], ("paper".to_string(), Some(2.6667)));
        let older = vec![("paper".to_string(), Some(2.3))];
        assert_eq!(regressions(&rows, &older, 0.2).len(), 1);
        assert!(regressions(&rows, &older, 0.6).is_empty());
        assert!(markdown(&info, &rows).contains("| paper |"));
        assert_eq!(csv(&rows).lines().count(), 3);
    }

    #[test]
    fn a_timer_that_reads_near_zero_prints_n_a() {
        let v = vec![
            ("unlit".to_string(), String::new(), None),
            ("sss".to_string(), String::new(), None),
        ];
        // llvmpipe: the floor's timer reads 0.03 ms in a 20 ms frame.
        let idle = |interval: f64| Samples {
            gpu_ms: vec![0.03; 5],
            cpu_ms: vec![0.05; 5],
            interval_ms: vec![interval; 5],
            errors: vec![],
        };
        let rows = rows(&v, &[idle(20.0), idle(300.0)], 0);
        assert!(rows.iter().all(|r| r.gpu.is_none() && r.ratio.is_none()));
        assert_eq!(rows[1].interval_ratio, Some(15.0));
        let md = markdown(&RunInfo::default(), &rows);
        assert!(md.contains("| sss | n/a | - |"), "{md}");
    }
}
