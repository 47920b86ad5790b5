//! Fuzz the whole reader: the input is `Header`, `Cell_H` and one data file separated
//! by `\0\0`; every level directory the Header may name (`Level_0`..`Level_3`) gets the
//! same `Cell_H` and `Cell_D_00000`. Then read the plotfile and all of its fields.
#![no_main]

use std::path::PathBuf;
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;

fn scratch() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let base = std::path::Path::new("/dev/shm");
        let base = if base.is_dir() {
            base.to_path_buf()
        } else {
            std::env::temp_dir()
        };
        base.join(format!("amray-fuzz-read-{}", std::process::id()))
    })
}

fuzz_target!(|data: &[u8]| {
    // Header and Cell_H are text (no NUL); the data file may hold anything.
    let cut = |b: &[u8]| b.windows(2).position(|w| w == [0, 0]).map(|i| (i, i + 2));
    let Some((h_end, c_start)) = cut(data) else {
        return;
    };
    let (header, rest) = (&data[..h_end], &data[c_start..]);
    let (cell_h, fab) = match cut(rest) {
        Some((c_end, f_start)) => (&rest[..c_end], &rest[f_start..]),
        None => (rest, &[][..]),
    };
    let dir = scratch();
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("Header"), header).unwrap();
    for l in 0..4 {
        let level = dir.join(format!("Level_{l}"));
        std::fs::create_dir_all(&level).unwrap();
        std::fs::write(level.join("Cell_H"), cell_h).unwrap();
        std::fs::write(level.join("Cell_D_00000"), fab).unwrap();
    }
    if let Ok(h) = amray::io::plotfile::read(dir) {
        let _ = h.validate_data();
    }
});
