//! Helpers shared by the integration tests of `amray`.

pub mod bad_plotfiles;
