//! The built-in modules of the perceptual-motor side, one file each. A
//! module here may use the kernel, the module contract and the loader's
//! value helpers; it never reaches into another module.

pub mod audio;
pub mod speech;
pub mod temporal;

use crate::module::Module;

/// Instances of this folder's modules for a new model, in the order their
/// trace columns and buffers are made.
pub(crate) fn standard() -> Vec<Box<dyn Module + Send>> {
    vec![
        Box::new(speech::SpeechModule::default()),
        Box::new(speech::Microphone::default()),
        Box::new(audio::AudioModule::default()),
        Box::new(temporal::TemporalModule::default()),
    ]
}
