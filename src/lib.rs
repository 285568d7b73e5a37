//! lathe — bodies of revolution, exact mesh booleans, a software renderer.
//!
//! The crate is layered; imports go down only:
//! `geom` ← `mesh` ← (`profile`/`revolve`, `boolean`, `io`) ← `scene` ← `render` ← the `lathe` CLI.
//! `cases` (seeded generated boolean cases) sits beside `scene`, shared by tests and benchmarks.
//! See `README.md` for the user-facing picture and each module's docs for its design.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod boolean;
pub mod cases;
pub mod geom;
pub mod io;
pub mod mesh;
pub mod profile;
pub mod profile2d;
pub mod render;
pub mod revolve;
pub mod scene;

pub use boolean::{boolean, boolean_n, BooleanError, Op, Solid};
pub use mesh::{Material, Mesh, MeshError, SourceTag, Validity};
pub use profile::{Profile, ProfileError};
pub use revolve::{revolve, RevolveOptions};
pub use scene::Scene;
