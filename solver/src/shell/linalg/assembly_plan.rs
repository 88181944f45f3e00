//! A record of where the blocks of one assembly went, replayed by the next.
//! A model delivers its Hessian blocks in the same order at every assembly
//! (triangle by triangle, a fixed topology), so the destination of the k-th
//! block, found once by a search through the sparse pattern, is the k-th entry
//! here the next time: a sequential read instead of a binary search and the
//! cache misses on the way to it. Each entry keeps the node pair it was found
//! for; a call that does not match (another caller, a changed order) finds its
//! destination afresh and the record is rewritten from there on.

/// Destinations `T` of the blocks of an assembly, in call order.
#[derive(Clone, Debug)]
pub struct AssemblyPlan<T> {
    entries: Vec<(u32, u32, T)>,
    /// The entry the next call is checked against.
    next: usize,
}

impl<T> Default for AssemblyPlan<T> {
    fn default() -> Self {
        Self { entries: Vec::new(), next: 0 }
    }
}

impl<T: Copy> AssemblyPlan<T> {
    /// Starts a new assembly: the next call is checked against the first entry.
    pub fn restart(&mut self) {
        self.next = 0;
    }

    /// The destination of block `(a, b)`: the recorded one if this call
    /// repeats the recorded assembly, else `find()`, recorded in its place.
    pub fn destination(&mut self, a: u32, b: u32, find: impl FnOnce() -> T) -> T {
        let k = self.next;
        self.next += 1;
        match self.entries.get(k) {
            Some(&(ra, rb, target)) if (ra, rb) == (a, b) => target,
            _ => {
                let target = find();
                self.entries.truncate(k);
                self.entries.push((a, b, target));
                target
            }
        }
    }

    /// Entries recorded.
    pub fn len(&self) -> usize {
        self.entries.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    #[test]
    fn a_repeated_assembly_is_answered_from_the_record() {
        let searches = Cell::new(0);
        let find = |a: u32, b: u32| {
            searches.set(searches.get() + 1);
            10 * a + b
        };
        let mut plan = AssemblyPlan::default();
        let order = [(3, 1), (2, 2), (5, 0)];
        for _ in 0..3 {
            plan.restart();
            for &(a, b) in &order {
                assert_eq!(plan.destination(a, b, || find(a, b)), 10 * a + b);
            }
        }
        assert_eq!(searches.get(), 3, "only the first assembly searches");
        assert_eq!(plan.len(), 3);
    }

    #[test]
    fn a_different_call_is_searched_and_rewrites_the_record_from_there() {
        let mut plan = AssemblyPlan::default();
        for &(a, b) in &[(1, 0), (2, 1), (3, 2)] {
            plan.destination(a, b, || (a, b));
        }
        plan.restart();
        assert_eq!(plan.destination(1, 0, || unreachable!("recorded")), (1, 0));
        // The second call differs: searched, and the record after it dropped.
        assert_eq!(plan.destination(4, 4, || (4, 4)), (4, 4));
        assert_eq!(plan.len(), 2);
        plan.restart();
        assert_eq!(plan.destination(1, 0, || unreachable!("recorded")), (1, 0));
        assert_eq!(plan.destination(4, 4, || unreachable!("recorded")), (4, 4));
        // A longer assembly extends the record.
        assert_eq!(plan.destination(3, 2, || (3, 2)), (3, 2));
        assert_eq!(plan.len(), 3);
    }
}
