//! The imaginal module (spec §5.5): requests and modification requests
//! complete after `:imaginal-delay` (0.2 s); busy meanwhile.

use crate::buffer::BufferId;
use crate::error::EngineError;
use crate::kernel::{Action, Event, Kernel};
use crate::module::{BufferDef, Module, ModuleId, Request};
use crate::sched::Priority;
use crate::time::seconds_to_ms;
use crate::trace::Level;

#[derive(Clone, Default)]
pub struct ImaginalModule {
    busy: bool,
    error: bool,
}

impl ImaginalModule {
    fn delay(&self, k: &mut Kernel) -> u64 {
        let ms = seconds_to_ms(f64::from(k.params.imaginal_delay)).max(0);
        if k.params.vidt {
            k.rng.randomize_time_ms(ms, 3).max(0) as u64
        } else {
            ms as u64
        }
    }

    fn start(
        &mut self,
        k: &mut Kernel,
        me: ModuleId,
        buffer: BufferId,
        request: &Request,
        modify: bool,
    ) -> Result<(), EngineError> {
        if self.busy {
            k.warn("Imaginal request made to the IMAGINAL buffer while the imaginal module was busy. New request ignored.");
            return Ok(());
        }
        self.busy = true;
        self.error = false;
        let spec = k.store_spec(request.clone());
        let delay = self.delay(k);
        let action = if modify {
            Action::ModuleModBuffer { buffer, spec }
        } else {
            Action::SetBufferFromSpec { buffer, spec }
        };
        // ACT-R's goal-style modules set their buffer at priority -100, so
        // a production fired at the same millisecond (priority 0) and its
        // actions go first (spec §5.2 lists the core's priorities).
        k.schedule(
            delay,
            Priority::num(-100),
            Event {
                module: me,
                level: Level::Low,
                maintenance: false,
                action,
                detail: None,
            },
        );
        Ok(())
    }
}

impl Module for ImaginalModule {
    fn roots(&self, _roots: &mut crate::module::Roots) -> bool {
        // Holds no chunk between events.
        true
    }
    fn name(&self) -> &str {
        "IMAGINAL"
    }
    fn buffers(&self) -> Vec<BufferDef> {
        let mut b = BufferDef::new("imaginal");
        b.spread = 1.0;
        b.spread_param = Some("IMAGINAL-ACTIVATION".into());
        vec![b]
    }
    fn reset(&mut self, _k: &mut Kernel, _me: ModuleId) {
        *self = ImaginalModule::default();
    }
    fn request(
        &mut self,
        k: &mut Kernel,
        me: ModuleId,
        buffer: BufferId,
        request: &Request,
    ) -> Result<(), EngineError> {
        self.start(k, me, buffer, request, false)
    }
    fn mod_request(
        &mut self,
        k: &mut Kernel,
        me: ModuleId,
        buffer: BufferId,
        request: &Request,
    ) -> Result<(), EngineError> {
        self.start(k, me, buffer, request, true)
    }
    fn scheduled_action_done(&mut self, _k: &mut Kernel, _me: ModuleId, _buffer: BufferId) {
        self.busy = false;
    }
    fn busy(&self) -> bool {
        self.busy
    }
    fn error(&self) -> bool {
        self.error
    }
    crate::module_any!();
    crate::module_copy!();
}
