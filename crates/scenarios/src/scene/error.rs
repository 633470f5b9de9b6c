//! The error of scene files.

use std::fmt;
use std::path::PathBuf;

use talus_pfem::PfemError;

use super::locate::{self, SpanIndex};

/// A place in a scene file: line and column, both counted from 1 (columns in characters).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    /// The line, from 1.
    pub line: usize,
    /// The column, from 1.
    pub column: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}, column {}", self.line, self.column)
    }
}

/// Everything that can go wrong reading a scene or building its simulation.
///
/// Messages name the field by its path in the file (`bodies[0].spacing`,
/// `materials[1].elastic.poisson`, `boundaries[0].contact.friction_deg`) and, when the scene
/// was read from text, end with its line: `bodies[0].spacing: must be positive, got -1
/// (line 12, column 11)`.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The text is not TOML, or does not fit the schema: an unknown key, a missing required
    /// field, a value of the wrong type, an unknown variant name.
    #[error("{}", display_toml(.field.as_deref(), .message, .location))]
    Toml {
        /// The path of the key concerned, when it could be found (for an unknown key, the
        /// key itself; for a missing field, the field).
        field: Option<String>,
        /// What is wrong, e.g. "unknown field `poison`, expected `young` or `poisson`".
        message: String,
        /// Where in the text.
        location: Option<Location>,
        /// The TOML reader's error, whose display shows the line with a caret.
        source: Box<toml::de::Error>,
    },
    /// A value is out of its range or inconsistent with the rest of the scene.
    #[error("{field}: {reason}{}", display_location(.location))]
    Invalid {
        /// The field's path in the file, e.g. `bodies[0].spacing`.
        field: String,
        /// What is wrong, with the value found, e.g. "must be positive, got -1".
        reason: String,
        /// Where the field is written, when the scene was read from text and the field is
        /// written at all (else the table it belongs to, if that is written).
        location: Option<Location>,
    },
    /// The scene is valid but its simulation could not be set up (e.g. the mesh of a body
    /// could not be built).
    #[error("setting up the simulation: {0}")]
    Build(PfemError),
    /// The scene could not be written as TOML.
    #[error("writing the scene as TOML: {0}")]
    Write(Box<toml::ser::Error>),
}

fn display_location(location: &Option<Location>) -> String {
    match location {
        Some(l) => format!(" ({l})"),
        None => String::new(),
    }
}

fn display_toml(field: Option<&str>, message: &str, location: &Option<Location>) -> String {
    match field {
        Some(f) => format!("{f}: {message}{}", display_location(location)),
        None => format!("{message}{}", display_location(location)),
    }
}

impl SceneError {
    /// The path of the field concerned, if the error concerns one.
    pub fn field(&self) -> Option<&str> {
        match self {
            SceneError::Toml { field, .. } => field.as_deref(),
            SceneError::Invalid { field, .. } => Some(field),
            _ => None,
        }
    }

    /// Where in the text the error lies, if known.
    pub fn location(&self) -> Option<Location> {
        match self {
            SceneError::Toml { location, .. } | SceneError::Invalid { location, .. } => *location,
            _ => None,
        }
    }

    /// The error with its line and column in `text`, the scene's TOML, when it names a field
    /// written there (errors found after reading, such as [`Scene::resource_refusals`]).
    ///
    /// [`Scene::resource_refusals`]: super::Scene::resource_refusals
    pub fn located_in(mut self, text: &str) -> Self {
        if let Some(index) = SpanIndex::new(text) {
            self.locate(&index, text);
        }
        self
    }

    /// A validation error naming `field`.
    pub(crate) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        SceneError::Invalid {
            field: field.into(),
            reason: reason.into(),
            location: None,
        }
    }

    /// A pfem input error as a validation error (pfem names the scene's field), any other
    /// pfem error as [`SceneError::Build`].
    pub(crate) fn from_pfem_input(e: PfemError) -> Self {
        match e {
            PfemError::InvalidInput { field, reason } => SceneError::invalid(field, reason),
            other => SceneError::Build(other),
        }
    }

    /// Sets the location of a validation error from the text's span index.
    pub(crate) fn locate(&mut self, index: &SpanIndex, text: &str) {
        if let SceneError::Invalid {
            field, location, ..
        } = self
        {
            *location = index
                .offset_of(field)
                .map(|offset| locate::location(text, offset));
        }
    }

    /// The error of the TOML reader, with the path of the key it concerns.
    pub(crate) fn from_toml(e: toml::de::Error, text: &str, index: Option<&SpanIndex>) -> Self {
        let mut message = e.message().trim_end().to_owned();
        let span = e.span();
        let mut location = span.clone().map(|s| locate::location(text, s.start));
        let mut field = match (index, &span) {
            (Some(index), Some(span)) => index.path_at(span.start).map(str::to_owned),
            _ => None,
        };
        // An unknown or missing field is named by the message: add it to the table's path.
        let named = ["unknown field `", "missing field `"]
            .iter()
            .find_map(|prefix| {
                let rest = message.strip_prefix(prefix)?;
                Some(rest[..rest.find('`')?].to_owned())
            });
        if let Some(key) = named {
            let path = match field.take() {
                Some(p) if p == key || p.ends_with(&format!(".{key}")) => p,
                Some(p) => format!("{p}.{key}"),
                None => {
                    // A table missing at the top level: the error points at the start of the
                    // text, which says nothing.
                    if message.starts_with("missing") {
                        location = None;
                    }
                    key.clone()
                }
            };
            if key == "gravity" && path != "gravity" {
                message.push_str("; gravity is a top-level key: write it above the first [table]");
            }
            field = Some(path);
        }
        // A contact law is read whole (to refuse the fields its law does not take), so an
        // unknown law is reported at the table: it is its `law` that is wrong.
        if message.starts_with("unknown variant")
            && let Some(path) = field.as_mut().filter(|p| p.ends_with(".contact"))
        {
            path.push_str(".law");
        }
        // The reader's "duplicate key" does not say which.
        if message == "duplicate key"
            && let Some(key) = span.and_then(|s| text.get(s))
        {
            message = format!("duplicate key `{key}`");
        }
        SceneError::Toml {
            field,
            message,
            location,
            source: Box::new(e),
        }
    }
}
