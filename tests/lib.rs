//! Shared helpers for the integration tests.

use std::path::PathBuf;

/// The `shared/` folder beside the checkout (test ROMs, disks), if present.
pub fn shared_dir() -> Option<PathBuf> {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = here.parent()?.parent()?.join("shared");
    dir.is_dir().then_some(dir)
}
