//! Interned names: chunk names, slot names, production names, strings.

use std::collections::HashMap;

/// An interned upper-case name (chunk, production, buffer or any Lisp symbol).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SymbolId(pub u32);

/// An interned slot name. Slots get small dense ids so that chunk slot
/// vectors and per-slot indexes are arrays, not maps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SlotId(pub u32);

/// An interned string value (exact text; compared case-insensitively through
/// its folded form).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct StrId(pub u32);

/// A generic interner from text to dense ids.
#[derive(Default, Debug, Clone)]
pub struct Interner {
    names: Vec<Box<str>>,
    ids: HashMap<Box<str>, u32>,
}

impl Interner {
    pub fn intern(&mut self, name: &str) -> u32 {
        if let Some(&id) = self.ids.get(name) {
            return id;
        }
        let id = self.names.len() as u32;
        self.names.push(name.into());
        self.ids.insert(name.into(), id);
        id
    }
    pub fn get(&self, name: &str) -> Option<u32> {
        self.ids.get(name).copied()
    }
    pub fn name(&self, id: u32) -> &str {
        &self.names[id as usize]
    }
    pub fn len(&self) -> usize {
        self.names.len()
    }
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }
}

/// All interners of one model.
#[derive(Default, Debug, Clone)]
pub struct Names {
    symbols: Interner,
    slots: Interner,
    strings: Interner,
    /// For each string id, the id of its upper-cased form (ACT-R compares
    /// strings in slots case-insensitively).
    folded: Vec<u32>,
}

impl Names {
    pub fn symbol(&mut self, name: &str) -> SymbolId {
        SymbolId(self.symbols.intern(name))
    }
    pub fn find_symbol(&self, name: &str) -> Option<SymbolId> {
        self.symbols.get(name).map(SymbolId)
    }
    pub fn symbol_name(&self, id: SymbolId) -> &str {
        self.symbols.name(id.0)
    }
    pub fn slot(&mut self, name: &str) -> SlotId {
        SlotId(self.slots.intern(name))
    }
    pub fn find_slot(&self, name: &str) -> Option<SlotId> {
        self.slots.get(name).map(SlotId)
    }
    pub fn slot_name(&self, id: SlotId) -> &str {
        self.slots.name(id.0)
    }
    pub fn slot_count(&self) -> usize {
        self.slots.len()
    }
    pub fn string(&mut self, text: &str) -> StrId {
        let id = self.strings.intern(text);
        while self.folded.len() < self.strings.len() {
            let i = self.folded.len() as u32;
            let upper = self.strings.name(i).to_uppercase();
            let f = self.strings.intern(&upper);
            self.folded.push(f);
        }
        StrId(id)
    }
    pub fn string_text(&self, id: StrId) -> &str {
        self.strings.name(id.0)
    }
    /// The case-folded identity of a string, for equality tests.
    pub fn folded(&self, id: StrId) -> u32 {
        self.folded[id.0 as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strings_fold_case() {
        let mut n = Names::default();
        let a = n.string("Dog");
        let b = n.string("DOG");
        let c = n.string("cat");
        assert_ne!(a, b);
        assert_eq!(n.folded(a), n.folded(b));
        assert_ne!(n.folded(a), n.folded(c));
        assert_eq!(n.string_text(a), "Dog");
    }
}
