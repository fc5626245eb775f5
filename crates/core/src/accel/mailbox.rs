//! Mailboxing for spatial subdivisions, where one primitive sits in many cells: remember the
//! primitives a query has already tested (Amanatides & Woo 1987), in a small direct-mapped cache
//! so that queries stay thread-safe and allocation-free. A cache miss only costs a repeated
//! test, never a wrong answer.

/// The last primitive tested in each of 16 slots.
pub(crate) struct Mailbox([u32; 16]);

impl Mailbox {
    pub fn new() -> Self {
        Self([u32::MAX; 16])
    }

    /// True if `prim` was seen (and remembers it otherwise).
    #[inline(always)]
    pub fn seen(&mut self, prim: u32) -> bool {
        let slot = &mut self.0[prim as usize & 15];
        if *slot == prim {
            return true;
        }
        *slot = prim;
        false
    }
}
