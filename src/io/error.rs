//! Errors: [`IoError`] names the file and what to do; [`Fault`] is what a parser found before
//! it knows the path ([`Fault::at`] attaches it).

use std::path::{Path, PathBuf};

/// Errors reading or writing a volume file; each names the file and what to do.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The file could not be opened, read or written.
    #[error("{}: {source} (check the path and its permissions)", path.display())]
    Os {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// Neither the extension nor the first bytes name a known format.
    #[error("{}: unknown format (readable: .tif/.tiff, .nrrd/.nhdr, .msk, .lbl; writable: .tif/.tiff, .nrrd, .nhdr)", path.display())]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// The file is malformed.
    #[error("{}: invalid file: {reason}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The file ends before what its header says it holds.
    #[error("{}: truncated: {reason} (the file may be incomplete; copy it again)", path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
        /// What is missing.
        reason: String,
    },
    /// A valid file using something this reader does not implement.
    #[error("{}: unsupported: {reason} (convert it, e.g. with Fiji or tifffile, to uncompressed or LZW/Deflate TIFF or NRRD)", path.display())]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// What is not supported.
        reason: String,
    },
    /// Loading would need more memory than allowed.
    #[error("{}: needs {need} bytes for one channel, more than the limit of {limit} bytes (raise FLUORENDER_MAX_ALLOC_MB, or crop/split the data)", path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Bytes needed.
        need: u64,
        /// The limit.
        limit: u64,
    },
    /// A channel or time index past the end.
    #[error("{}: {what} {index} does not exist (the file has {count}; indices start at 0)", path.display())]
    OutOfRange {
        /// The file.
        path: PathBuf,
        /// `channel` or `time point`.
        what: &'static str,
        /// Index asked for.
        index: usize,
        /// How many there are.
        count: usize,
    },
    /// Something to write does not fit the format or another argument.
    #[error("{}: cannot write: {reason}", path.display())]
    Unwritable {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
}

/// A problem found by a parser, before the file path is attached ([`Fault::at`]).
#[derive(Debug)]
pub enum Fault {
    /// OS error.
    Io(std::io::Error),
    /// Malformed.
    Invalid(String),
    /// Ends early.
    Truncated(String),
    /// Not implemented.
    Unsupported(String),
    /// Over the limit.
    TooLarge {
        /// Bytes needed.
        need: u64,
        /// The limit.
        limit: u64,
    },
    /// Channel index past the end (index, count).
    NoChannel(usize, usize),
}

impl Fault {
    /// The error naming `path`.
    pub fn at(self, path: &Path) -> IoError {
        let path = path.to_path_buf();
        match self {
            Fault::Io(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => IoError::Truncated {
                path,
                reason: e.to_string(),
            },
            Fault::Io(source) => IoError::Os { path, source },
            Fault::Invalid(reason) => IoError::Invalid { path, reason },
            Fault::Truncated(reason) => IoError::Truncated { path, reason },
            Fault::Unsupported(reason) => IoError::Unsupported { path, reason },
            Fault::TooLarge { need, limit } => IoError::TooLarge { path, need, limit },
            Fault::NoChannel(index, count) => IoError::OutOfRange {
                path,
                what: "channel",
                index,
                count,
            },
        }
    }
}
