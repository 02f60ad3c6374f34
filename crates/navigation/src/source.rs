//! Where the model comes from: the bundled `models/navigation.lisp` (read
//! at build time) or a file a researcher gives; read once, run many times.

use std::path::{Path, PathBuf};

use actr_reader::Sexpr;

use crate::NavError;

/// The bundled model file's text.
pub const BUNDLED_MODEL: &str = include_str!("../../../models/navigation.lisp");

/// A model file, read and parsed (and compiled once for each body it runs
/// with, as subjects need it: `compiled.rs`).
#[derive(Debug)]
pub struct ModelSource {
    /// Where it came from: `None` for the bundled model.
    pub path: Option<PathBuf>,
    text: String,
    forms: Vec<Sexpr>,
    pub(crate) templates: crate::compiled::Templates,
}

/// A clone compiles again when it runs (compiled models are not cloned).
impl Clone for ModelSource {
    fn clone(&self) -> ModelSource {
        ModelSource {
            path: self.path.clone(),
            text: self.text.clone(),
            forms: self.forms.clone(),
            templates: Default::default(),
        }
    }
}

impl ModelSource {
    fn from_text(path: Option<PathBuf>, text: String) -> Result<ModelSource, NavError> {
        let name = path
            .as_ref()
            .map_or("models/navigation.lisp".to_string(), |p| {
                p.display().to_string()
            });
        let forms = actr_reader::read_all(&text).map_err(|e| NavError::ModelText {
            path: name,
            message: e.to_string(),
        })?;
        Ok(ModelSource {
            path,
            text,
            forms,
            templates: Default::default(),
        })
    }

    /// The model bundled with cognav.
    pub fn bundled() -> ModelSource {
        // The bundled file is read by this crate's tests: it parses.
        Self::from_text(None, BUNDLED_MODEL.to_string()).unwrap_or_else(|e| panic!("{e}"))
    }

    /// A model file.
    pub fn from_file(path: &Path) -> Result<ModelSource, NavError> {
        let text = std::fs::read_to_string(path).map_err(|e| NavError::ModelText {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_text(Some(path.to_path_buf()), text)
    }

    pub fn text(&self) -> &str {
        &self.text
    }

    pub fn forms(&self) -> &[Sexpr] {
        &self.forms
    }

    /// A name for messages and records.
    pub fn name(&self) -> String {
        self.path
            .as_ref()
            .map_or("bundled models/navigation.lisp".into(), |p| {
                p.display().to_string()
            })
    }

    /// A hash of the text (FNV-1a, 64 bits, hex): any change to the file
    /// changes it, so records can tell which model made them.
    pub fn fingerprint(&self) -> String {
        fingerprint(&self.text)
    }
}

/// A hash of a text (FNV-1a, 64 bits, hex), for the model and the maze
/// files a replication's settings record.
pub fn fingerprint(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Two sources are the same model when their texts are.
impl PartialEq for ModelSource {
    fn eq(&self, other: &Self) -> bool {
        self.text == other.text
    }
}

impl Default for ModelSource {
    fn default() -> Self {
        ModelSource::bundled()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_character_changes_the_fingerprint() {
        let a = ModelSource::bundled();
        let b = ModelSource::from_text(None, format!("{} ", a.text())).unwrap();
        assert_ne!(a.fingerprint(), b.fingerprint());
        assert_eq!(a.fingerprint(), ModelSource::bundled().fingerprint());
        assert_eq!(a.fingerprint().len(), 16);
    }

    #[test]
    fn a_file_that_does_not_read_is_an_error_naming_it() {
        let e = ModelSource::from_text(Some("x.lisp".into()), "(a".into()).unwrap_err();
        assert!(e.to_string().contains("x.lisp"), "{e}");
    }
}
