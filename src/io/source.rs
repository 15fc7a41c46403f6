//! Random access to a file by position (positioned reads, so rayon workers read strips of the
//! same file at once without sharing a cursor), with every read checked against the length.

use super::Fault;
use std::fs::File;
use std::path::Path;

/// An open file read by position.
#[derive(Debug)]
pub struct Source {
    file: File,
    len: u64,
}

impl Source {
    /// Opens `path` for reading.
    pub fn open(path: &Path) -> std::io::Result<Self> {
        let file = File::open(path)?;
        let len = file.metadata()?.len();
        Ok(Self { file, len })
    }

    /// File length in bytes.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Whether the file is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Fills `buf` from `offset`; a range past the end is `Fault::Truncated` naming `what`.
    pub fn read_exact_at(&self, buf: &mut [u8], offset: u64, what: &str) -> Result<(), Fault> {
        if !fits(offset, buf.len() as u64, self.len) {
            return Err(Fault::Truncated(format!(
                "{what} at byte {offset} (+{} bytes) lies past the end of the file ({} bytes)",
                buf.len(),
                self.len
            )));
        }
        read_at(&self.file, buf, offset).map_err(Fault::Io)
    }

    /// Reads `n` bytes at `offset` into a new buffer (checked before allocating).
    pub fn read_vec(&self, offset: u64, n: u64, what: &str) -> Result<Vec<u8>, Fault> {
        if !fits(offset, n, self.len) {
            return Err(Fault::Truncated(format!(
                "{what} at byte {offset} (+{n} bytes) lies past the end of the file ({} bytes)",
                self.len
            )));
        }
        let mut v = vec![0u8; n as usize];
        read_at(&self.file, &mut v, offset).map_err(Fault::Io)?;
        Ok(v)
    }
}

/// Whether `offset .. offset + n` lies inside a file of `len` bytes.
pub fn fits(offset: u64, n: u64, len: u64) -> bool {
    matches!(offset.checked_add(n), Some(e) if e <= len)
}

#[cfg(unix)]
fn read_at(file: &File, buf: &mut [u8], offset: u64) -> std::io::Result<()> {
    std::os::unix::fs::FileExt::read_exact_at(file, buf, offset)
}

#[cfg(windows)]
fn read_at(file: &File, mut buf: &mut [u8], mut offset: u64) -> std::io::Result<()> {
    use std::os::windows::fs::FileExt;
    while !buf.is_empty() {
        let n = file.seek_read(buf, offset)?;
        if n == 0 {
            return Err(std::io::ErrorKind::UnexpectedEof.into());
        }
        buf = &mut buf[n..];
        offset += n as u64;
    }
    Ok(())
}
