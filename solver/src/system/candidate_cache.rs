//! Reuse of broad-phase candidates between nearby configurations (a Verlet list).
//!
//! A list gathered at configuration q₀ with margin `M` contains every primitive pair
//! whose boxes come within `m` of each other at any configuration, or over any step,
//! whose vertices all stay within `D` of where they were at q₀, provided `m + 2D ≤ M`:
//! each box then lies inside its q₀ box grown by `D`. Filtering the list by the exact
//! box test gives the same pairs a fresh gather would, at the cost of one box test
//! per listed pair instead of a descent of every tree. Newton's late iterations move
//! the bodies by micrometres, so most evaluations are served from one list.

use super::candidates::{gather_candidates, Candidate, Configuration, CopyView};
use super::{AffineMap, ContactSystem};
use std::sync::Mutex;

/// Extra margin (as a multiple of the barrier's activation distance d̂) a list is
/// gathered with: the distance its vertices may travel, twice over, before it is
/// gathered again.
const SKIN_PER_D_HAT: f64 = 4.0;

/// The last list gathered: at which copy placements, with which margin.
#[derive(Debug)]
struct List {
    maps: Vec<AffineMap>,
    margin: f64,
    candidates: Vec<Candidate>,
}

/// A contact system's candidate list, refreshed when the bodies have moved too far.
/// Cloning a system starts its clone with no list.
#[derive(Debug, Default)]
pub struct CandidateCache(Mutex<Option<List>>);

impl Clone for CandidateCache {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl ContactSystem {
    /// Every candidate pair whose (swept, when `end` is given) primitive boxes come
    /// within `margin` of each other: the same pairs as [`gather_candidates`], taken
    /// from the cached list when it covers the request (filtering keeps the list's canonical
    /// order, so a served query equals a fresh gather).
    pub(super) fn candidates(
        &self,
        start: Configuration<'_>,
        end: Option<Configuration<'_>>,
        margin: f64,
    ) -> Vec<Candidate> {
        let mut cached = self.candidate_cache.0.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some(list) = cached.as_ref() {
            let travel = [Some(start), end].into_iter().flatten().map(|c| self.largest_travel(&list.maps, c.q));
            if margin + 2.0 * travel.fold(0.0, f64::max) <= list.margin {
                return self.filtered(&list.candidates, start, end, margin);
            }
        }
        if end.is_some() {
            // A long step's swept boxes cover too much to be worth keeping.
            return gather_candidates(self, start, end, margin);
        }
        let list_margin = margin + SKIN_PER_D_HAT * self.params.d_hat;
        let candidates = gather_candidates(self, start, None, list_margin);
        let filtered = self.filtered(&candidates, start, None, margin);
        let maps = (0..self.copies.len()).map(|c| self.copy_affine_map(start.q, c)).collect();
        *cached = Some(List { maps, margin: list_margin, candidates });
        filtered
    }

    /// The largest distance (mm) any vertex of any copy travels along the step `dq` from `q`.
    pub(super) fn largest_step_travel(&self, q: &nalgebra::DVector<f64>, dq: &nalgebra::DVector<f64>) -> f64 {
        let maps: Vec<AffineMap> = (0..self.copies.len()).map(|c| self.copy_affine_map(q, c)).collect();
        self.largest_travel(&maps, &(q + dq))
    }

    /// The largest distance (mm) any vertex of any copy is from where it was under `maps`:
    /// `|ΔA·x̄ + Δt| ≤ ‖ΔA‖_F·max|x̄| + |Δt|`.
    fn largest_travel(&self, maps: &[AffineMap], q: &nalgebra::DVector<f64>) -> f64 {
        maps.iter()
            .enumerate()
            .map(|(c, (linear, translation))| {
                let (now_linear, now_translation) = self.copy_affine_map(q, c);
                let body = &self.bodies[self.copies[c].body];
                (now_linear - linear).norm() * body.primitive_trees.largest_offset()
                    + (now_translation - translation).norm()
            })
            .fold(0.0, f64::max)
    }

    /// The pairs of `list` whose exact boxes pass the gather's own test now.
    fn filtered(
        &self,
        list: &[Candidate],
        start: Configuration<'_>,
        end: Option<Configuration<'_>>,
        margin: f64,
    ) -> Vec<Candidate> {
        let views: Vec<CopyView> = (0..self.copies.len()).map(|c| CopyView::new(self, c, start, end)).collect();
        list.iter()
            .copied()
            .filter(|candidate| {
                let (a, b) = candidate.copies();
                candidate.boxes_overlap(&views[a], &views[b], margin)
            })
            .collect()
    }
}

#[cfg(test)]
impl ContactSystem {
    /// The copy placements the cached list was gathered at, if any.
    pub(super) fn cached_list_placements(&self) -> Option<Vec<AffineMap>> {
        self.candidate_cache.0.lock().unwrap().as_ref().map(|list| list.maps.clone())
    }
}
