//! The one error type for bad input: what went wrong, in which file, at which line or element.
//!
//! Every importer and validator returns [`InputError`]; its `Display` is the message the CLI
//! prints and the page shows, e.g. `layout.obj:812: face refers to vertex 9051, file has 9000`.

use std::fmt;

/// Where in a file the problem is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Location {
    /// The file as a whole (empty, too large, ...).
    File,
    /// A 1-based line of a text file.
    Line(usize),
    /// A named element, e.g. `face 12`, `vertex 7`, `triangle 3`, `edge (4, 9)`.
    Element(String),
}

/// What kind of problem it is (for tests and programmatic handling).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// Reading the file failed (missing, permissions).
    Io,
    /// No data at all.
    Empty,
    /// The file ends in the middle of an element.
    Truncated,
    /// Unparseable text or an unknown format.
    Syntax,
    /// A coordinate or value is NaN or infinite.
    NonFinite,
    /// An index is zero (OBJ), negative or beyond the vertex count.
    BadIndex,
    /// A face with fewer than three (distinct) vertices.
    ShortFace,
    /// A face with zero area or a segment that is otherwise unusable.
    Degenerate,
    /// An edge shared by more than two faces.
    NonManifold,
    /// The layout lies farther from the surface than the deviation margin.
    FarFromSurface,
    /// Over one of the program's size limits.
    TooLarge,
    /// A value outside its allowed range (threshold, option, parameter).
    OutOfRange,
}

/// A bad-input error naming the file and the line or element.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    pub file: String,
    pub location: Location,
    pub kind: ErrorKind,
    pub message: String,
}

impl InputError {
    pub fn new(file: impl Into<String>, location: Location, kind: ErrorKind, message: impl Into<String>) -> Self {
        InputError { file: file.into(), location, kind, message: message.into() }
    }
    /// An error about the file as a whole.
    pub fn file(file: impl Into<String>, kind: ErrorKind, message: impl Into<String>) -> Self {
        Self::new(file, Location::File, kind, message)
    }
    /// An error at a 1-based line.
    pub fn line(file: impl Into<String>, line: usize, kind: ErrorKind, message: impl Into<String>) -> Self {
        Self::new(file, Location::Line(line), kind, message)
    }
    /// An error at a named element (`face 12`).
    pub fn element(file: impl Into<String>, element: impl Into<String>, kind: ErrorKind, message: impl Into<String>) -> Self {
        Self::new(file, Location::Element(element.into()), kind, message)
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.location {
            Location::File => write!(f, "{}: {}", self.file, self.message),
            Location::Line(l) => write!(f, "{}:{}: {}", self.file, l, self.message),
            Location::Element(e) => write!(f, "{}: {}: {}", self.file, e, self.message),
        }
    }
}

impl std::error::Error for InputError {}

/// Any error the library returns.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    #[error("{0}")]
    Input(#[from] InputError),
    /// A bad option or combination of options (CLI exit 2).
    #[error("{0}")]
    Usage(String),
    /// A feature a later issue fills in.
    #[error("not implemented yet: {0}")]
    NotImplemented(String),
    /// The user cancelled a long run.
    #[error("cancelled")]
    Cancelled,
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
