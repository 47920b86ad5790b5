//! One module per subcommand.

pub mod bench;
pub mod convert;
pub mod demo;
pub mod gpu;
pub mod info;
pub mod movie;
pub mod optics;
pub mod quality;
pub mod render;
pub mod view;
