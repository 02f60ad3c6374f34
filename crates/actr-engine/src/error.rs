//! The engine's error type.

use actr_reader::{ReadError, Span};

#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// The model file could not be read as Lisp.
    #[error("{0}")]
    Read(#[from] ReadError),
    /// A form of the model is wrong; `span` is where.
    #[error("{}:{}: {message}", span.line, span.col)]
    Load { span: Span, message: String },
    /// Something went wrong while the model ran.
    #[error("{0}")]
    Runtime(String),
}

impl EngineError {
    pub fn load(span: Span, message: impl Into<String>) -> EngineError {
        EngineError::Load {
            span,
            message: message.into(),
        }
    }
    /// Where in the file the error is, if known.
    pub fn span(&self) -> Option<Span> {
        match self {
            EngineError::Read(e) => Some(e.span),
            EngineError::Load { span, .. } => Some(*span),
            EngineError::Runtime(_) => None,
        }
    }
}
