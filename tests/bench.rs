//! The benchmark end to end, in its shortest form: it writes the table, CSV,
//! JSON and chart without overwriting anything, and `--baseline` gives a CI
//! job an exit status.

mod common;

use common::*;

fn bench(args: &[&str]) -> std::process::Output {
    let mut all = vec!["bench", "--quick", "--frames", "2", "--warmup", "0"];
    all.extend_from_slice(args);
    run_sample(&all)
}

#[test]
fn bench_writes_reports_and_flags_regressions() {
    if !display_or_skip("bench_writes_reports_and_flags_regressions") {
        return;
    }
    let dir = temp_dir("bench");
    let out = dir.to_str().unwrap();
    let common = ["--variants", "fast", "--error-poses", "1", "--out", out];
    let o = bench(&common);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let table = String::from_utf8_lossy(&o.stdout);
    for name in ["| unlit |", "| paper |", "| fast |"] {
        assert!(table.contains(name), "{table}");
    }
    for ext in ["md", "csv", "json", "png"] {
        assert!(dir.join(format!("bench.{ext}")).is_file(), "bench.{ext}");
    }
    let first = dir.join("bench.json");
    let json = std::fs::read_to_string(&first).unwrap();
    assert!(json.contains("\"name\":\"fast\""), "{json}");

    // A second run never overwrites the first; against it, with a noise
    // figure no run can exceed, nothing regressed.
    let mut again = common.to_vec();
    again.extend_from_slice(&["--baseline", first.to_str().unwrap(), "--noise", "100"]);
    let o = bench(&again);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.join("bench-2.json").is_file());

    // A baseline where every interval ratio was 0 makes each variant a
    // regression.
    let zero = dir.join("zero.json");
    let zeroed: String = json
        .lines()
        .map(|l| match l.find("\"interval_ratio\":") {
            Some(i) if l.starts_with("{\"name\":") => {
                let rest = &l[i + 17..];
                let end = rest.find(',').unwrap();
                format!("{}\"interval_ratio\":0.0{}\n", &l[..i], &rest[end..])
            }
            _ => format!("{l}\n"),
        })
        .collect();
    std::fs::write(&zero, zeroed).unwrap();
    let mut worse = common.to_vec();
    worse.extend_from_slice(&["--baseline", zero.to_str().unwrap(), "--noise", "0.1"]);
    let o = bench(&worse);
    assert_eq!(
        o.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("regression: paper"));
}

#[test]
fn bench_mistakes_are_one_line() {
    let o = run_sample(&["bench", "--variants", "bogus"]);
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("bogus") && e.trim().lines().count() == 1, "{e}");
}
