//! Program loaders: raw memory images and absolute-loader (.LDA, paper tape) files.
//!
//! .LDA format (rt11.md §2.2): blocks of `001 000 count_lo count_hi addr_lo addr_hi
//! data... checksum`, where the count includes the six header bytes and the checksum makes
//! the byte sum of the whole block, checksum included, zero modulo 256. Zero bytes between
//! blocks are skipped (leader and trailer). A block with count 6 ends the tape; its address
//! is the start address, and an odd address means "do not start".

use thiserror::Error;

/// Errors from loading a program. Messages name the place and the problem; the caller
/// adds the file name.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum LoadError {
    /// The image does not fit in USER RAM.
    #[error("{len} bytes at {addr:06o} run past the end of user RAM (157777)")]
    TooBig {
        /// Load address.
        addr: u16,
        /// Image length.
        len: usize,
    },
    /// A bad block header.
    #[error("offset {offset}: expected block start 001 000, found {found:03o}")]
    BadHeader {
        /// Byte offset in the file.
        offset: usize,
        /// The byte found.
        found: u8,
    },
    /// A block runs past the end of the file.
    #[error("offset {offset}: block of {count} bytes is truncated (file ends at {len})")]
    Truncated {
        /// Byte offset of the block.
        offset: usize,
        /// Its byte count.
        count: usize,
        /// The file length.
        len: usize,
    },
    /// A block's count is smaller than its header.
    #[error("offset {offset}: byte count {count} is less than the 6-byte header")]
    BadCount {
        /// Byte offset of the block.
        offset: usize,
        /// Its byte count.
        count: usize,
    },
    /// Checksum mismatch.
    #[error("offset {offset}: bad checksum in block for address {addr:06o}")]
    Checksum {
        /// Byte offset of the block.
        offset: usize,
        /// The block's load address.
        addr: u16,
    },
    /// The tape has no end block.
    #[error("no end block (count 6) before the end of the file")]
    NoEnd,
}

/// Highest USER RAM address + 1.
pub const RAM_END: usize = 0o160000;

/// Copies a raw image into `mem` at `addr`.
pub fn load_image(mem: &mut [u8], data: &[u8], addr: u16) -> Result<(), LoadError> {
    let start = addr as usize;
    if start + data.len() > RAM_END {
        return Err(LoadError::TooBig {
            addr,
            len: data.len(),
        });
    }
    mem[start..start + data.len()].copy_from_slice(data);
    Ok(())
}

/// One data block of an absolute-loader tape.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LdaBlock {
    /// Load address.
    pub addr: u16,
    /// Data bytes.
    pub data: Vec<u8>,
}

/// A parsed absolute-loader tape.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Lda {
    /// Data blocks in tape order.
    pub blocks: Vec<LdaBlock>,
    /// Start address, `None` when the end block's address is odd.
    pub start: Option<u16>,
}

/// Parses an absolute-loader tape.
pub fn parse_lda(data: &[u8]) -> Result<Lda, LoadError> {
    let mut pos = 0;
    let mut blocks = Vec::new();
    loop {
        while pos < data.len() && data[pos] == 0 {
            pos += 1;
        }
        if pos >= data.len() {
            return Err(LoadError::NoEnd);
        }
        let offset = pos;
        if data[pos] != 1 || data.get(pos + 1) != Some(&0) {
            let found = if data[pos] != 1 {
                data[pos]
            } else {
                data.get(pos + 1).copied().unwrap_or(0)
            };
            return Err(LoadError::BadHeader { offset, found });
        }
        if pos + 6 > data.len() {
            return Err(LoadError::Truncated {
                offset,
                count: 6,
                len: data.len(),
            });
        }
        let count = u16::from_le_bytes([data[pos + 2], data[pos + 3]]) as usize;
        let addr = u16::from_le_bytes([data[pos + 4], data[pos + 5]]);
        if count < 6 {
            return Err(LoadError::BadCount { offset, count });
        }
        if pos + count + 1 > data.len() {
            return Err(LoadError::Truncated {
                offset,
                count,
                len: data.len(),
            });
        }
        let sum = data[pos..=pos + count]
            .iter()
            .fold(0u8, |s, &b| s.wrapping_add(b));
        if sum != 0 {
            return Err(LoadError::Checksum { offset, addr });
        }
        if count == 6 {
            let start = (addr & 1 == 0).then_some(addr);
            return Ok(Lda { blocks, start });
        }
        blocks.push(LdaBlock {
            addr,
            data: data[pos + 6..pos + count].to_vec(),
        });
        pos += count + 1;
    }
}

/// Loads a tape into `mem`; returns the start address if the tape gives one.
pub fn load_lda(mem: &mut [u8], data: &[u8]) -> Result<Option<u16>, LoadError> {
    let lda = parse_lda(data)?;
    for b in &lda.blocks {
        load_image(mem, &b.data, b.addr)?;
    }
    Ok(lda.start)
}

/// Builds an absolute-loader tape (used by tests and tools).
pub fn build_lda(blocks: &[LdaBlock], start: Option<u16>) -> Vec<u8> {
    fn block(out: &mut Vec<u8>, addr: u16, data: &[u8]) {
        let count = (data.len() + 6) as u16;
        let begin = out.len();
        out.extend_from_slice(&[1, 0]);
        out.extend_from_slice(&count.to_le_bytes());
        out.extend_from_slice(&addr.to_le_bytes());
        out.extend_from_slice(data);
        let sum = out[begin..].iter().fold(0u8, |s, &b| s.wrapping_add(b));
        out.push(sum.wrapping_neg());
    }
    let mut out = Vec::new();
    for b in blocks {
        block(&mut out, b.addr, &b.data);
    }
    block(&mut out, start.unwrap_or(1), &[]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lda_round_trip() {
        let blocks = vec![
            LdaBlock {
                addr: 0o1000,
                data: vec![1, 2, 3, 4],
            },
            LdaBlock {
                addr: 0o2000,
                data: vec![5],
            },
        ];
        let mut tape = vec![0, 0, 0];
        tape.extend(build_lda(&blocks, Some(0o1000)));
        let lda = parse_lda(&tape).unwrap();
        assert_eq!(lda.blocks, blocks);
        assert_eq!(lda.start, Some(0o1000));
        let mut mem = vec![0u8; 0o200000];
        assert_eq!(load_lda(&mut mem, &tape), Ok(Some(0o1000)));
        assert_eq!(&mem[0o1000..0o1004], &[1, 2, 3, 4]);
    }

    #[test]
    fn lda_errors() {
        let good = build_lda(
            &[LdaBlock {
                addr: 0o1000,
                data: vec![1, 2],
            }],
            None,
        );
        let mut bad = good.clone();
        bad[6] ^= 1;
        assert_eq!(
            parse_lda(&bad),
            Err(LoadError::Checksum {
                offset: 0,
                addr: 0o1000
            })
        );
        assert!(matches!(
            parse_lda(&good[..5]),
            Err(LoadError::Truncated { .. })
        ));
        assert!(matches!(
            parse_lda(&good[..9]),
            Err(LoadError::NoEnd) | Err(LoadError::Truncated { .. })
        ));
        assert!(matches!(
            parse_lda(&[2, 0, 0]),
            Err(LoadError::BadHeader { offset: 0, .. })
        ));
        assert_eq!(parse_lda(&good).unwrap().start, None);
    }

    #[test]
    fn image_too_big() {
        let mut mem = vec![0u8; 0o200000];
        assert!(load_image(&mut mem, &[0; 0o160000], 0).is_ok());
        assert_eq!(
            load_image(&mut mem, &[0; 2], 0o157777),
            Err(LoadError::TooBig {
                addr: 0o157777,
                len: 2
            })
        );
    }
}
