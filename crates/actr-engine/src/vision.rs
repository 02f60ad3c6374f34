//! The vision module over a visicon (spec §5.6). Filled in with the
//! subsymbolic issue; for now it owns its two buffers.

use crate::module::{BufferDef, Module};

#[derive(Default)]
pub struct VisionModule {}

impl Module for VisionModule {
    fn name(&self) -> &str {
        "VISION"
    }
    fn buffers(&self) -> Vec<BufferDef> {
        let mut loc = BufferDef::new("visual-location");
        loc.always_copy = true;
        vec![loc, BufferDef::new("visual")]
    }
    crate::module_any!();
}

/// The visicon commands (`add-visicon-features` and friends).
pub fn command(
    _m: &mut crate::model::Model,
    head: &str,
    _args: &[actr_reader::Sexpr],
    span: actr_reader::Span,
) -> Result<(), crate::error::EngineError> {
    Err(crate::error::EngineError::load(
        span,
        format!("{} is not supported yet", head.to_lowercase()),
    ))
}
