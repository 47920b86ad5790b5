//! Screenshots and saved scenes: numbered files in the output directory
//! (`amray-view-0001.png`, `amray-view-0001.toml`), written atomically by the library's
//! writers, never over an existing file.

use std::path::{Path, PathBuf};

use amray::image::{ToneMap, write_image};
use amray::{Image, Scene};

/// The most numbered files looked through for a free name.
const MAX_NUMBER: u32 = 9999;

/// The first `amray-view-NNNN.<ext>` in `dir` that does not exist.
pub fn next_free(dir: &Path, ext: &str) -> anyhow::Result<PathBuf> {
    (1..=MAX_NUMBER)
        .map(|n| dir.join(format!("amray-view-{n:04}.{ext}")))
        .find(|p| !p.exists())
        .ok_or_else(|| {
            anyhow::anyhow!(
                "{}: amray-view-0001.{ext} to amray-view-{MAX_NUMBER}.{ext} all exist",
                dir.display()
            )
        })
}

/// Write `image` as a PNG through `tone` to the next free name in `dir`.
pub fn screenshot(dir: &Path, image: &Image, tone: &ToneMap) -> anyhow::Result<PathBuf> {
    let path = next_free(dir, "png")?;
    write_image(&path, image, tone)?;
    Ok(path)
}

/// Write `scene` as TOML to the next free name in `dir`.
pub fn save_scene(dir: &Path, scene: &Scene) -> anyhow::Result<PathBuf> {
    let path = next_free(dir, "toml")?;
    scene.save(&path)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use amray::scene::DataSource;

    #[test]
    fn files_are_numbered_and_never_overwritten() {
        let dir = tempfile::tempdir().unwrap();
        let h = amray::synth::Preset::Data1
            .generate(&amray::synth::SynthOptions::default())
            .unwrap();
        let scene = Scene::for_dataset(&h, DataSource::synth("data1", None));
        let a = save_scene(dir.path(), &scene).unwrap();
        let b = save_scene(dir.path(), &scene).unwrap();
        assert_eq!(a.file_name().unwrap(), "amray-view-0001.toml");
        assert_eq!(b.file_name().unwrap(), "amray-view-0002.toml");
        assert_eq!(Scene::load(&a).unwrap(), scene);
        let image = Image::new(4, 3);
        let p = screenshot(dir.path(), &image, &ToneMap::default()).unwrap();
        assert_eq!(p.file_name().unwrap(), "amray-view-0001.png");
        assert!(std::fs::metadata(&p).unwrap().len() > 0);
    }
}
