//! Guest PDP-11 programs from `roms/`, assembled from their MACRO-11 sources when this
//! crate is built (see build.rs). No assembled binary of the project's own sources is kept
//! in the repository.

/// One assembled program.
#[derive(Debug, Clone, Copy)]
pub struct Program {
    /// The directory name under roms/.
    pub name: &'static str,
    /// Address of the first byte of `image`.
    pub base: u16,
    /// The `.END` start address, if given.
    pub start: Option<u16>,
    /// Bytes from `base` to the highest placed address (gaps are zero).
    pub image: &'static [u8],
    /// The assembler's listing.
    pub listing: &'static str,
}

include!(concat!(env!("OUT_DIR"), "/programs.rs"));

/// The program assembled from `roms/NAME/NAME.mac`.
pub fn get(name: &str) -> Option<&'static Program> {
    PROGRAMS.iter().find(|p| p.name == name)
}
