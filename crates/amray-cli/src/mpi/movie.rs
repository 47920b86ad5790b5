//! `amray movie` on several ranks: one dataset, a camera path; every frame rendered in
//! parts and composited, rank 0 writing the frames, `movie.toml` and the MP4 as the
//! one-process command does. Rank 0 alone looks at the directory and tells the others
//! which frames are missing, so that the ranks agree even without a shared file system.

use anyhow::{Result, bail};

use amray::camera::CameraPath;
use amray::image::{Exposure, FitsHeader, write_image_with};
use amray::scene::Scene;
use amray::series::series_tone_map;
use amray_mpi::World;

use super::ranked::Ranked;
use super::render::{print_report, refuse_unsupported};
use crate::commands::movie::record::{MovieRecord, PathRecord};
use crate::commands::movie::{MovieArgs, encode_mp4, frame_dir, frame_name, remove_stale_temps};
use crate::commands::render as cmd;

/// Run `amray movie` as one of several ranks.
pub fn movie(args: &MovieArgs, world: &'static World) -> Result<()> {
    let r = &args.render;
    refuse_unsupported(r)?;
    let dir = frame_dir(args)?;
    if r.label_time {
        bail!("under mpirun, movie frames carry no --label-time (run it in one process)");
    }
    let base_file = args.from.as_deref().or(r.scene.as_deref());
    let base = cmd::load_scene(base_file)?;
    let paths = amray::series::expand_outputs(&r.paths)?;
    if paths.len() > 1 {
        bail!("under mpirun, movie takes one dataset (series run in one process)");
    }
    let data = cmd::data_source(r, paths.first(), base.as_ref(), base_file)?;
    let ds = data.open()?;
    let h = &ds.hierarchy;
    let (scene, _) = cmd::build_scene(r, base, base_file, data.clone(), h)?;
    anyhow::ensure!(
        scene.render.max_level.is_none(),
        "render.max_level applies to single images: series and movies draw every level"
    );
    if let Some(d) = args.orbit.filter(|d| !d.is_finite()) {
        bail!("--orbit must be a finite number of degrees, got {d}");
    }
    let path = match (&args.to, args.orbit) {
        (Some(to), _) => CameraPath::Between {
            a: scene.camera,
            b: Scene::load_checked(to)?.camera,
        },
        (None, degrees) => CameraPath::Orbit {
            base: scene.camera,
            degrees: degrees.unwrap_or(0.0),
        },
    };
    let ranked = Ranked::new(world, h, &scene.field, scene.render.memory_budget)?;
    let optics = ranked.optics(&scene.transfer_function)?;
    let n = args.frames;
    let size = [scene.image.width, scene.image.height];

    // Rank 0 claims the directory and says which frames are missing.
    let mut missing = vec![0u8; n as usize];
    if world.is_root() {
        std::fs::create_dir_all(dir)?;
        remove_stale_temps(dir)?;
        let record = MovieRecord {
            renderer: None,
            frames: n,
            label_time: false,
            path: match &path {
                CameraPath::Orbit { degrees, .. } => PathRecord::Orbit { degrees: *degrees },
                CameraPath::Between { b, .. } => PathRecord::To { camera: *b },
            },
            outputs: vec![&data],
            scene: &scene,
        };
        let has_frames = (0..n).any(|i| dir.join(frame_name(i)).is_file());
        record.claim(dir, has_frames)?;
        for (i, m) in missing.iter_mut().enumerate() {
            *m = u8::from(!dir.join(frame_name(i as u32)).is_file());
        }
    }
    world.broadcast_bytes(&mut missing);

    let render = |i: u32| ranked.frame(world, &path.camera(i, n), size, &optics, &scene.render);
    let exposure = match r.exposure {
        None if scene.auto_exposure_by_default(base_file.is_some()) => Some(Exposure::Auto),
        e => e,
    };
    // Every rank renders the first frame for an auto exposure: it is measured on rank 0.
    let mut first = match exposure {
        Some(Exposure::Auto) => Some(render(0)?),
        _ => None,
    };
    let tone = series_tone_map(scene.tone_map, exposure, || {
        let image = first.as_ref().and_then(|f| f.image.clone());
        // Other ranks never write: any exposure does for them.
        Ok::<_, anyhow::Error>(image.unwrap_or_else(|| amray::Image::new(1, 1)))
    })?;
    let mut rendered = 0;
    // The last frame's figures, not its image: one frame's image alive at a time.
    let mut last = [0; 7];
    for i in 0..n {
        if missing[i as usize] == 0 {
            continue;
        }
        let frame = match first.take().filter(|_| i == 0) {
            Some(f) => f,
            None => render(i)?,
        };
        if let Some(image) = &frame.image {
            let fits = FitsHeader::for_view(
                h.origin(),
                &scene.field,
                &scene.transfer_function,
                &path.camera(i, n),
                size[0],
                size[1],
            );
            write_image_with(&dir.join(frame_name(i)), image, &tone, &fits)?;
        }
        rendered += 1;
        last = frame.figures();
    }
    let figures = world.gather_on_root(last);
    let regions = world.gather_on_root(ranked.region_figures(world.rank()));
    if let (Some(figures), Some(regions)) = (figures, regions) {
        println!(
            "{}: {n} frames on {} ranks ({rendered} rendered, {} reused); the last frame:",
            dir.display(),
            world.size(),
            n - rendered
        );
        print_report(&figures, &regions);
        encode_mp4(dir)?;
    }
    Ok(())
}
