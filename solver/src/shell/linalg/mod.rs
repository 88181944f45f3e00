//! The sparse linear algebra of the Newton system: the system itself ([`sparse_system`]: its fixed
//! pattern and assembly, its factorization and solve, and the split triangular solves), the
//! replayed [`assembly_plan`], the fill-reducing [`ordering`], [`conjugate_gradients`] for the
//! mixed-precision refinement, [`subnormal_flush`] and the [`hessian_sink`] element Hessians go to.

pub mod assembly_plan;
pub mod conjugate_gradients;
pub mod hessian_sink;
pub mod ordering;
pub mod sparse_system;
pub mod subnormal_flush;
