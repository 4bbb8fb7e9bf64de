//! The soak run's short form (docs/ROBUSTNESS.md), as CI runs it: `skin-sample soak
//! --quick` on a small window. It must pass (memory flat, no GL errors, no
//! drift, every fault check held) and report every fault it injected.
//! The long form is a command a person runs (docs/ROBUSTNESS.md).

mod common;

/// 64x48 rather than the default size: the same script and checks at a
/// quarter of the pixels, so the CI form stays well under a minute on
/// llvmpipe.
const CI_SIZE: &str = "64x48";

/// The value of `key` in the soak's JSON line, or in its `faults`, as text.
fn field(json: &str, key: &str) -> String {
    use skin_sample::util::json::{parse, Value};
    let v = parse(json.as_bytes()).unwrap_or_else(|e| panic!("{e}: {json}"));
    let soak = v.get("soak").unwrap_or_else(|| panic!("no soak in {json}"));
    let found = soak
        .get(key)
        .or_else(|| soak.get("faults")?.get(key))
        .unwrap_or_else(|| panic!("no {key} in {json}"));
    match found {
        Value::Bool(b) => b.to_string(),
        Value::Number(x) => x.to_string(),
        other => panic!("{key}: {} in {json}", other.kind()),
    }
}

/// One quick soak: its exit status, its JSON line and its stderr.
fn quick_soak() -> (std::process::ExitStatus, String, String) {
    let out = common::run_sample(&["soak", "--quick", "--size", CI_SIZE]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{stderr}");
    let json = stdout
        .lines()
        .find(|l| l.starts_with("{\"soak\":"))
        .unwrap_or_else(|| panic!("no JSON line: {stdout} {stderr}"))
        .to_string();
    eprintln!("{json}");
    (out.status, json, stderr)
}

/// Whether the run's only failure is the frame-time drift.
fn only_drift_failed(json: &str) -> bool {
    use skin_sample::tools::soak::plan::DRIFT_FAILURE;
    use skin_sample::util::json::{parse, Value};
    let v = parse(json.as_bytes()).unwrap_or_else(|e| panic!("{e}: {json}"));
    match v.get("soak").and_then(|s| s.get("failures")) {
        Some(Value::Array(failures)) => {
            !failures.is_empty()
                && failures
                    .iter()
                    .all(|f| matches!(f, Value::String(s) if s.starts_with(DRIFT_FAILURE)))
        }
        _ => false,
    }
}

#[test]
fn quick_soak_passes_and_injects_every_fault() {
    if !common::display_or_skip("quick_soak_passes_and_injects_every_fault") {
        return;
    }
    let (mut status, mut json, mut stderr) = quick_soak();
    // The drift is judged against the machine's own speed, which on a shared
    // VM can change within the run: once in CI every look slowed alike (1.65
    // to 2.29 times, memory flat), and the same build then passed. A drift
    // alone is run once more; a cost that grows every frame drifts in both.
    if only_drift_failed(&json) {
        eprintln!("note: the only failure was the frame-time drift; running the soak once more");
        (status, json, stderr) = quick_soak();
    }
    let json = json.as_str();
    assert!(status.success(), "{json}\n{stderr}");
    assert_eq!(field(json, "passed"), "true", "{json}");
    assert_eq!(
        field(json, "frames"),
        skin_sample::tools::soak::plan::QUICK_FRAMES.to_string()
    );
    assert_eq!(field(json, "gl_errors"), "0");
    let resizes = skin_sample::tools::soak::plan::RESIZE_STORM_FRAMES + 1;
    assert_eq!(field(json, "resizes"), resizes.to_string());
    assert_eq!(
        field(json, "zero_size_frames"),
        skin_sample::tools::soak::plan::ZERO_SIZE_FRAMES.to_string()
    );
    assert_eq!(field(json, "suspends"), "1");
    assert_eq!(field(json, "focus_losses"), "3");
    assert!(field(json, "model_switches").parse::<u64>().unwrap() > 10);
    assert!(stderr.contains("soak: passed"), "{stderr}");
}

#[test]
fn only_a_drift_alone_is_run_again() {
    use skin_sample::tools::soak::plan::DRIFT_FAILURE;
    let line = |failures: &str| format!(r#"{{"soak":{{"passed":false,"failures":[{failures}]}}}}"#);
    let drift = format!(r#""{DRIFT_FAILURE}: per look: paper 2.286""#);
    assert!(only_drift_failed(&line(&drift)));
    assert!(!only_drift_failed(&line(&format!(
        r#"{drift},"3 GL errors (passes: head)""#
    ))));
    assert!(!only_drift_failed(&line(r#""3 GL errors (passes: head)""#)));
    assert!(!only_drift_failed(&line("")));
}
