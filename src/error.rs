//! The one error type of the crate: a one-line message that names the file and, where there is
//! one, the line it came from.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Where in an input file something was declared.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The file (shared by every node parsed from it).
    pub file: Arc<PathBuf>,
    /// 1-based line number; 0 when unknown.
    pub line: u32,
}

impl Location {
    /// A location in `file` at `line`.
    pub fn new(file: Arc<PathBuf>, line: u32) -> Self {
        Self { file, line }
    }

    /// The directory relative paths in this file are resolved against.
    pub fn dir(&self) -> &Path {
        self.file.parent().unwrap_or_else(|| Path::new("."))
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(f, "{}:{}", self.file.display(), self.line)
        } else {
            write!(f, "{}", self.file.display())
        }
    }
}

/// A user-facing error. Displayed as `file:line: message` (or `file: message`, or `message`),
/// always on one line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error {
    /// The file the error is about, if any.
    pub file: Option<PathBuf>,
    /// The line in that file, if known.
    pub line: Option<u32>,
    /// What went wrong.
    pub message: String,
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An error not tied to a file (bad command-line arguments, say).
    pub fn msg(message: impl Into<String>) -> Self {
        Self { file: None, line: None, message: one_line(message.into()) }
    }

    /// An error about a whole file (missing, unreadable, corrupt).
    pub fn file(file: impl AsRef<Path>, message: impl Into<String>) -> Self {
        Self { file: Some(file.as_ref().to_path_buf()), line: None, message: one_line(message.into()) }
    }

    /// An error about `line` of `file`.
    pub fn line(file: impl AsRef<Path>, line: u32, message: impl Into<String>) -> Self {
        Self {
            file: Some(file.as_ref().to_path_buf()),
            line: (line > 0).then_some(line),
            message: one_line(message.into()),
        }
    }

    /// An error at a parsed location.
    pub fn at(loc: &Location, message: impl Into<String>) -> Self {
        Self::line(loc.file.as_path(), loc.line, message)
    }
}

/// Keeps messages on one line, whatever a library put into them.
fn one_line(s: String) -> String {
    if s.contains(['\n', '\r']) {
        s.split(['\n', '\r']).map(str::trim).filter(|p| !p.is_empty()).collect::<Vec<_>>().join(" ")
    } else {
        s
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.file, self.line) {
            (Some(file), Some(line)) => write!(f, "{}:{}: {}", file.display(), line, self.message),
            (Some(file), None) => write!(f, "{}: {}", file.display(), self.message),
            _ => write!(f, "{}", self.message),
        }
    }
}

impl std::error::Error for Error {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_names_file_and_line_on_one_line() {
        let e = Error::line("a/b.xml", 12, "bad\nthing");
        assert_eq!(e.to_string(), "a/b.xml:12: bad thing");
        assert_eq!(Error::file("x.obj", "missing").to_string(), "x.obj: missing");
    }
}
