//! `amray view`: the interactive viewer, which lives in the amray-viewer crate; this
//! command only hands it its arguments.

pub use amray_viewer::ViewArgs;

/// Open the window.
pub fn run(args: ViewArgs) -> anyhow::Result<()> {
    amray_viewer::run(args)
}
