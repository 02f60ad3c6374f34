//! Retrieval: the candidate set, the activation equation and the choice
//! (spec §3.2–3.7).

use crate::chunk::{values_equal, ChunkId, ValueKey};
use crate::kernel::Kernel;
use crate::module::{Modifier, Request, SlotSpec};
use crate::params::NegativeSji;
use crate::value::Value;

/// The parts of one chunk's activation, for the `:act` trace.
#[derive(Clone, Debug, Default)]
pub struct ActivationParts {
    pub base: f32,
    pub spreading: f32,
    pub partial: f32,
    pub noise: f32,
    pub total: f32,
}

impl Kernel {
    fn param_value(&self, request: &Request, name: &str) -> Option<Value> {
        self.names.find_symbol(name).and_then(|s| request.param(s))
    }

    pub fn has_declarative_finst(&self, chunk: ChunkId) -> bool {
        let chunk = self.chunks.resolve(chunk);
        let span = crate::time::seconds_to_ms(f64::from(self.params.declarative_finst_span));
        let now = self.now as i64;
        self.dm
            .finsts
            .iter()
            .any(|&(c, t)| c == chunk && now - t <= span)
    }

    pub fn add_declarative_finst(&mut self, chunk: ChunkId) {
        let chunk = self.chunks.resolve(chunk);
        let span = crate::time::seconds_to_ms(f64::from(self.params.declarative_finst_span));
        let now = self.now as i64;
        self.dm
            .finsts
            .retain(|&(c, t)| c != chunk && now - t <= span);
        self.dm.finsts.insert(0, (chunk, now));
        self.dm.finsts.truncate(self.params.declarative_num_finsts);
    }

    /// Similarity of two slot values (spec §3.5).
    pub fn similarity(&self, a: Value, b: Value) -> f32 {
        let ka = ValueKey::of(a, &self.chunks, &self.names);
        let kb = ValueKey::of(b, &self.chunks, &self.names);
        if let Some(&s) = self.dm.similarities.get(&(ka, kb)) {
            return s;
        }
        if values_equal(a, b, &self.chunks, &self.names) {
            self.params.ms
        } else {
            self.params.md
        }
    }

    /// The fan-based associative strength S_ji from source j to chunk i.
    fn sji(&mut self, j: ChunkId, i: ChunkId, mas: f32) -> f32 {
        let j = self.chunks.resolve(j);
        let ci = self.chunks.chunk(i);
        let mut slotsof = ci
            .slots
            .iter()
            .filter(|&&(_, v)| matches!(v, Value::Chunk(c) if self.chunks.resolve(c) == j))
            .count() as f32;
        if i == j {
            slotsof += 1.0;
        }
        if slotsof == 0.0 {
            return 0.0;
        }
        let slots_j = 1.0 + self.chunks.chunk(j).fan_in as f32;
        let s = mas - (slots_j / slotsof).ln();
        if s < 0.0 {
            match self.params.nsji {
                NegativeSji::Allow => s,
                NegativeSji::ClampSilently => 0.0,
                NegativeSji::Warn => {
                    let (jn, inn) = (
                        self.chunk_name(j).to_string(),
                        self.chunk_name(i).to_string(),
                    );
                    self.warn(&format!(
                        "Calculating a negative Sji value of {} from {jn} to {inn}. Setting it to 0.",
                        crate::value::format_f32(s)
                    ));
                    0.0
                }
            }
        } else {
            s
        }
    }

    /// Spreading activation S_i from all source buffers.
    pub fn spreading(&mut self, i: ChunkId) -> f32 {
        let Some(mas) = self.params.mas else {
            return 0.0;
        };
        let mut total = 0.0f32;
        for b in 0..self.buffers.len() {
            let buf = &self.buffers[b];
            let (Some(c), spread) = (buf.chunk, buf.spread) else {
                continue;
            };
            if spread == 0.0 {
                continue;
            }
            let sources: Vec<ChunkId> = self
                .chunks
                .chunk(c)
                .slots
                .iter()
                .filter_map(|&(_, v)| v.as_chunk())
                .collect();
            if sources.is_empty() {
                continue;
            }
            let w = spread / sources.len() as f32;
            for j in sources {
                total += w * self.sji(j, i, mas);
            }
        }
        total
    }

    /// Partial-matching term P_i for a request.
    pub fn partial_match(&self, i: ChunkId, request: &Request, mp: f32) -> f32 {
        let chunk = self.chunks.chunk(i);
        let mut p = 0.0f32;
        for spec in &request.slots {
            let Some(want) = spec.value else { continue };
            let Some(have) = chunk.get(spec.slot) else {
                continue;
            };
            match spec.modifier {
                Modifier::Eq => p += mp * self.similarity(want, have),
                Modifier::Ne => {
                    if self.similarity(want, have) == self.params.ms {
                        p += mp * self.params.md;
                    }
                }
                _ => {}
            }
        }
        p
    }

    /// Compute a candidate's activation now (B + S + P + noise).
    pub fn activation(
        &mut self,
        i: ChunkId,
        request: &Request,
        mp: Option<f32>,
    ) -> ActivationParts {
        let base = self.base_level(i);
        let spreading = self.spreading(i);
        let partial = mp
            .map(|mp| self.partial_match(i, request, mp))
            .unwrap_or(0.0);
        let transient = match self.params.ans {
            Some(s) if s > 0.0 => self.rng.noise(s),
            _ => 0.0,
        };
        let permanent = self
            .chunks
            .chunk(i)
            .dm
            .as_ref()
            .map(|d| d.permanent_noise)
            .unwrap_or(0.0);
        let noise = transient + permanent;
        let total = base + spreading + partial + noise;
        if let Some(info) = self.chunks.chunk_mut(i).dm.as_deref_mut() {
            info.last_activation = Some(total);
        }
        ActivationParts {
            base,
            spreading,
            partial,
            noise,
            total,
        }
    }

    fn passes_finst_filter(&self, chunk: ChunkId, request: &Request) -> bool {
        match self.param_value(request, ":RECENTLY-RETRIEVED") {
            None => true,
            Some(Value::Symbol(s)) if self.names.symbol_name(s) == "NIL" => {
                !self.has_declarative_finst(chunk)
            }
            Some(_) => self.has_declarative_finst(chunk),
        }
    }

    /// Chunks that match a request exactly, in DM order.
    pub fn exact_matches(&self, request: &Request) -> Vec<ChunkId> {
        let mut out: Vec<ChunkId> = self
            .dm_candidates(request)
            .into_iter()
            .filter(|&c| request.slots.iter().all(|s| self.slot_matches(c, s)))
            .filter(|&c| self.passes_finst_filter(c, request))
            .collect();
        out.sort_by_key(|&c| self.chunks.chunk(c).dm.as_ref().map(|d| d.order));
        out
    }

    /// The partial-matching candidate set: the slot signature, inequality
    /// tests and finsts must hold; `=`/`-` mismatches only cost activation.
    pub fn partial_candidates(&self, request: &Request) -> Vec<ChunkId> {
        let structural = |s: &SlotSpec| -> bool { s.value.is_none() || s.modifier.is_inequality() };
        let mut out: Vec<ChunkId> = self
            .dm_candidates_by_signature(request)
            .into_iter()
            .filter(|&c| {
                request.slots.iter().all(|s| {
                    if structural(s) {
                        self.slot_matches(c, s)
                    } else {
                        self.chunks.chunk(c).get(s.slot).is_some()
                    }
                })
            })
            .filter(|&c| self.passes_finst_filter(c, request))
            .collect();
        out.sort_by_key(|&c| self.chunks.chunk(c).dm.as_ref().map(|d| d.order));
        out
    }

    fn dm_candidates_by_signature(&self, request: &Request) -> Vec<ChunkId> {
        let mut best: Option<&[ChunkId]> = None;
        for s in &request.slots {
            if s.value.is_none() && s.modifier == Modifier::Eq {
                continue;
            }
            let list = self.dm.with_slot(s.slot);
            if best.is_none_or(|b| list.len() < b.len()) {
                best = Some(list);
            }
        }
        best.map(<[ChunkId]>::to_vec)
            .unwrap_or_else(|| self.dm.members.clone())
    }

    /// Choose the chunk a request retrieves, with its activation; `None`
    /// is a retrieval failure.
    pub fn retrieve(&mut self, request: &Request) -> Option<(ChunkId, f32)> {
        let esc = self.params.esc;
        let mp = if esc {
            self.param_value(request, ":MP-VALUE")
                .and_then(Value::as_number)
                .map(|x| x as f32)
                .or(self.params.mp)
        } else {
            None
        };
        let mut candidates = if mp.is_some() {
            self.partial_candidates(request)
        } else {
            self.exact_matches(request)
        };
        if !esc {
            return candidates
                .into_iter()
                .min_by(|&a, &b| self.chunk_name(a).cmp(self.chunk_name(b)))
                .map(|c| (c, 0.0));
        }
        if mp.is_none() {
            // Exact matching visits the newest chunk first (as the reference).
            candidates.reverse();
        }
        let rt = self
            .param_value(request, ":RT-VALUE")
            .and_then(Value::as_number)
            .map(|x| x as f32)
            .unwrap_or(self.params.rt);
        let trace_act = self.params.act.is_some();
        let mut best: Vec<(ChunkId, f32)> = Vec::new();
        for c in candidates {
            let parts = self.activation(c, request, mp);
            if trace_act {
                self.trace_activation(c, &parts, mp.is_some());
            }
            match best.first() {
                Some(&(_, a)) if parts.total < a => {}
                Some(&(_, a)) if parts.total == a => best.push((c, parts.total)),
                _ => {
                    best.clear();
                    best.push((c, parts.total));
                }
            }
        }
        let chosen = if best.len() > 1 && self.params.er {
            let i = self.rng.random_int(best.len() as u64) as usize;
            best[i]
        } else {
            *best
                .iter()
                .min_by(|a, b| self.chunk_name(a.0).cmp(self.chunk_name(b.0)))?
        };
        if chosen.1 < rt {
            if trace_act {
                self.print_raw(&format!(
                    "No chunk above the retrieval threshold: {}\n",
                    crate::value::format_f32(rt)
                ));
            }
            return None;
        }
        if trace_act {
            let name = self.chunk_name(chosen.0).to_string();
            self.print_raw(&format!(
                "Chunk {name} with activation {} is the best\n",
                crate::value::format_f32(chosen.1)
            ));
        }
        Some(chosen)
    }

    /// The `:act` trace of one candidate. Completed against the reference
    /// text in the subsymbolic issue.
    fn trace_activation(&mut self, c: ChunkId, parts: &ActivationParts, _partial: bool) {
        let name = self.chunk_name(c).to_string();
        self.print_raw(&format!(
            "Chunk {name} has an activation of: {}\n",
            crate::value::format_f32(parts.total)
        ));
    }
}
