//! Helpers shared by the CLI tests: running the binary and locating fixtures.

use std::path::PathBuf;
use std::process::Output;

/// Run `amray` with `args`, returning its whole output.
pub fn amray(args: &[&str]) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_amray"))
        .args(args)
        .output()
        .expect("the amray binary runs")
}

/// Run `amray` and require success, returning stdout.
pub fn amray_ok(args: &[&str]) -> String {
    let out = amray(args);
    assert!(
        out.status.success(),
        "amray {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("stdout is UTF-8")
}

/// A plotfile fixture of the library's test data.
pub fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../amray/tests/data")
        .join(name)
}

/// Parse `amray info --json` output.
pub fn info_json(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["info", "--json"];
    all.extend_from_slice(args);
    serde_json::from_str(&amray_ok(&all)).expect("info --json prints JSON")
}
