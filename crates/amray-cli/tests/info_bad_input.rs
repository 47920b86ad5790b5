//! `amray info` on every broken plotfile of the library's bad-input corpus
//! (`crates/amray/tests/common/bad_plotfiles.rs`): a non-zero exit, an error message on
//! stderr that names the broken file, and no panic.

#[path = "../../amray/tests/common/bad_plotfiles.rs"]
mod bad_plotfiles;

use std::path::PathBuf;

use bad_plotfiles::Broken;

#[test]
fn info_fails_cleanly_on_every_broken_plotfile() {
    let fixtures = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../amray/tests/data");
    let tmp = tempfile::tempdir().unwrap();
    for kind in Broken::ALL {
        let dir = kind.build(&fixtures, tmp.path());
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_amray"))
            .arg("info")
            .arg(&dir)
            .output()
            .expect("the amray binary runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{kind:?}: info succeeded");
        assert!(!stderr.contains("panicked"), "{kind:?}: {stderr}");
        assert!(
            stderr.contains(kind.broken_file()),
            "{kind:?}: stderr does not name {}: {stderr}",
            kind.broken_file()
        );
    }
}
