//! What the chunk store gives back during a run.
//!
//! A buffer copy that merges into a declarative chunk at its clear (the
//! retrieval buffer's copy going back to its original, a visual-location
//! copy equal to one already in memory) stays addressable: its id may sit
//! in a slot, a binding, a module's state or a pending event, and its name
//! is an alias of the declarative chunk (`pp`, `chunk-slot-value` of the
//! old name work). Once that name is normalized (`:ncnar t :dcnn t` at
//! once, `:dcnn nil` at the end of the run) [`ChunkStore::chunk`] reads
//! the copy as the chunk it merged into, so the copy's own slots — equal to
//! that chunk's when it merged, and never read again — are released. The
//! copy keeps its record (name, alias, permanent noise, the chunk it was
//! copied from): ids are never reused, so nothing that holds one can find
//! another chunk under it.
//!
//! Under `:ncnar nil` a merged copy keeps its own name and its slots.

use super::{Chunk, ChunkId, ChunkStore};
use crate::value::Value;

impl ChunkStore {
    /// Does a merged copy read as the chunk it merged into (its name is
    /// normalized)?
    fn reads_as_merged(&self, id: ChunkId) -> bool {
        self.unnormalized.is_empty() || !self.unnormalized.contains(&id)
    }

    /// What a merged copy reads as (out of line: a read of an unmerged
    /// chunk, nearly all of them, tests one field).
    #[cold]
    #[inline(never)]
    pub(super) fn merged_chunk<'a>(&'a self, id: ChunkId, own: &'a Chunk) -> &'a Chunk {
        if self.reads_as_merged(id) {
            &self.chunks[self.resolve(id).0 as usize]
        } else {
            own
        }
    }

    /// Give back the slots of a merged copy that now reads as its DM chunk.
    pub(super) fn release_slots(&mut self, copy: ChunkId) {
        let c = &mut self.chunks[copy.0 as usize];
        if c.alias.is_some() && c.slots.capacity() > 0 {
            c.slots = Vec::new();
            self.released += 1;
        }
    }

    /// How many chunks hold their own slots: all but the merged copies that
    /// released theirs and the chunks freed as unreachable (what a long run
    /// keeps: docs/cli.md).
    pub fn holding_slots(&self) -> usize {
        self.chunks.len() - self.released - self.freed
    }

    /// How many slot values all chunks hold.
    pub fn slot_values(&self) -> usize {
        self.chunks.iter().map(|c| c.slots.len()).sum()
    }

    /// How many chunks were freed as unreachable ([`ChunkStore::free_unreached`]).
    pub fn freed(&self) -> usize {
        self.freed
    }

    /// Give back the slots of the chunks made from `from` on that nothing
    /// reaches: not in declarative memory, not merged, and not reached from
    /// `roots`, from a chunk made before `from`, from a DM chunk, or from a
    /// slot of a reached chunk. Their record and name stay (ids are never
    /// reused, and their names print as before). Returns how many were
    /// freed.
    pub(crate) fn free_unreached(&mut self, mut roots: Vec<ChunkId>, from: usize) -> usize {
        let n = self.chunks.len();
        let from = from.min(n);
        let mut reached = vec![0u64; n.div_ceil(64)];
        roots.extend((0..from as u32).map(ChunkId));
        roots.extend(
            (from..n)
                .filter(|&i| self.chunks[i].dm.is_some())
                .map(|i| ChunkId(i as u32)),
        );
        while let Some(c) = roots.pop() {
            let i = c.0 as usize;
            if i >= n || reached[i / 64] & (1 << (i % 64)) != 0 {
                continue;
            }
            reached[i / 64] |= 1 << (i % 64);
            let chunk = &self.chunks[i];
            roots.extend(chunk.alias);
            for &(_, v) in &chunk.slots {
                if let Value::Chunk(to) = v {
                    roots.push(to);
                }
            }
        }
        let mut freed = 0;
        for (i, c) in self.chunks.iter_mut().enumerate().skip(from) {
            let unreached = reached[i / 64] & (1 << (i % 64)) == 0;
            if unreached && c.alias.is_none() && c.dm.is_none() && c.slots.capacity() > 0 {
                c.slots = Vec::new();
                freed += 1;
            }
        }
        self.freed += freed;
        freed
    }

    /// How many merged copies released their slots.
    pub fn released(&self) -> usize {
        self.released
    }
}

#[cfg(test)]
mod tests {
    use super::super::*;

    #[test]
    fn a_merged_copy_reads_as_its_target_and_gives_back_its_slots() {
        let mut names = Names::default();
        let mut store = ChunkStore::default();
        let s = names.slot("A");
        let target = store.create(names.symbol("T"), vec![(s, Value::Int(1))]);
        let copy = store.copy(&mut names, target);
        store.merge_into(copy, target, Some(true));
        assert_eq!(store.released(), 1);
        assert_eq!(store.holding_slots(), 1);
        assert!(store.chunks[copy.0 as usize].slots.is_empty());
        assert_eq!(store.chunk(copy).get(s), Some(Value::Int(1)));
        assert_eq!(store.name(copy), store.own_name(target));
        assert_eq!(names.symbol_name(store.own_name(copy)), "T-0");
        assert_eq!(store.find(store.own_name(copy)), Some(copy));
    }

    #[test]
    fn an_unnormalized_copy_keeps_its_slots_until_its_name_is_normalized() {
        let mut names = Names::default();
        let mut store = ChunkStore::default();
        let s = names.slot("A");
        let target = store.create(names.symbol("T"), vec![(s, Value::Int(1))]);
        let later = store.copy(&mut names, target);
        let never = store.copy(&mut names, target);
        store.merge_into(later, target, Some(false));
        store.merge_into(never, target, None);
        assert_eq!(store.released(), 0);
        assert_eq!(store.name(later), store.own_name(later));
        store.normalize_names();
        assert_eq!(store.released(), 1);
        assert_eq!(store.name(later), store.own_name(target));
        assert_eq!(store.name(never), store.own_name(never));
        assert_eq!(store.chunk(never).get(s), Some(Value::Int(1)));
        assert_eq!(store.holding_slots(), 2);
    }
}
