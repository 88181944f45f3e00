//! Running a computation with subnormal numbers flushed to zero. A Cholesky
//! factor of a strongly diagonally dominant matrix (the mass term of a small
//! time step) decays exponentially away from the diagonal and reaches f32's
//! subnormal range, where every operation on such an entry takes a slow
//! microcode path (`docs/shell-convergence.md`, mixed-precision solves). As a preconditioner the
//! factor loses nothing by those entries being zero (they are below 10⁻³⁸;
//! the refinement works to 10⁻⁴).
//!
//! On x86-64 this sets the flush-to-zero and denormals-are-zero bits of the
//! thread's MXCSR for the duration of the closure and restores the previous
//! value afterwards, also when the closure panics. Elsewhere the closure runs
//! unchanged: results are the same up to those tiny entries, only slower
//! where subnormals occur.

/// Runs `f` with subnormal results and operands of SSE/AVX arithmetic on this
/// thread treated as zero.
pub fn with_subnormals_flushed<R>(f: impl FnOnce() -> R) -> R {
    let _guard = FlushGuard::new();
    f()
}

#[cfg(target_arch = "x86_64")]
struct FlushGuard {
    saved: u32,
}

#[cfg(target_arch = "x86_64")]
impl FlushGuard {
    /// MXCSR bit 15, flush to zero (subnormal results become 0), and bit 6,
    /// denormals are zero (subnormal operands read as 0).
    const FLUSH_BITS: u32 = (1 << 15) | (1 << 6);

    fn new() -> Self {
        let saved = read_mxcsr();
        write_mxcsr(saved | Self::FLUSH_BITS);
        Self { saved }
    }
}

#[cfg(target_arch = "x86_64")]
impl Drop for FlushGuard {
    fn drop(&mut self) {
        write_mxcsr(self.saved);
    }
}

#[cfg(target_arch = "x86_64")]
fn read_mxcsr() -> u32 {
    let mut value: u32 = 0;
    // SAFETY: `stmxcsr` stores the 4-byte control register to the given,
    // valid and writable address; it has no other effect.
    unsafe { std::arch::asm!("stmxcsr [{}]", in(reg) &mut value, options(nostack, preserves_flags)) };
    value
}

#[cfg(target_arch = "x86_64")]
fn write_mxcsr(value: u32) {
    // SAFETY: `ldmxcsr` loads the control register from the given valid
    // address; callers pass a value read by `stmxcsr` with only the flush
    // bits (defined, non-reserved) changed, so no exception is raised.
    // Not `readonly`: as an asm that may touch any memory it is a compiler
    // barrier, so no load, store or call of the flushed computation moves
    // across it (LLVM otherwise assumes the default floating-point mode).
    unsafe { std::arch::asm!("ldmxcsr [{}]", in(reg) &value, options(nostack, preserves_flags)) };
}

#[cfg(not(target_arch = "x86_64"))]
struct FlushGuard;

#[cfg(not(target_arch = "x86_64"))]
impl FlushGuard {
    fn new() -> Self {
        Self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::hint::black_box;

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn subnormal_results_are_flushed_inside_and_kept_outside() {
        let tiny = black_box(f32::MIN_POSITIVE);
        let halved = |x: f32| black_box(black_box(x) * 0.5);
        assert!(halved(tiny).is_subnormal(), "default arithmetic keeps subnormals");
        let inside = with_subnormals_flushed(|| halved(tiny));
        assert_eq!(inside, 0.0);
        assert!(halved(tiny).is_subnormal(), "the previous mode is restored");
        // Denormals-are-zero: a subnormal operand reads as zero.
        let subnormal = black_box(f32::from_bits(1));
        assert_eq!(with_subnormals_flushed(|| black_box(black_box(subnormal) + 0.0)), 0.0);
    }

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_previous_mode_is_restored_after_a_panic() {
        let before = read_mxcsr();
        let outcome = std::panic::catch_unwind(|| with_subnormals_flushed(|| panic!("inside")));
        assert!(outcome.is_err());
        assert_eq!(read_mxcsr(), before);
    }

    #[test]
    fn normal_arithmetic_is_unchanged() {
        let x = black_box(1.0e-30_f32);
        assert_eq!(with_subnormals_flushed(|| black_box(x * 3.0)), x * 3.0);
    }
}
