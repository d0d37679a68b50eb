//! The SIMD kernels of the step and the choice among them (docs/performance.md): the bars two
//! at a time and the central differences of a free node (Eq. 3) with SSE2 on x86-64
//! ([`sse2`], part of the architecture, so always there), and on other machines the bars one
//! at a time and the scalar central differences ([`integrate_free`]'s fallback), the same
//! IEEE operations in the same order, so every force and position is bitwise the same on either
//! path. With `solver::view`, the only unsafe code of the solver: the kernels read the view's
//! arrays through its pointers.

#[cfg(target_arch = "x86_64")]
mod sse2;

use super::chunk::Chunk;
use super::view::{Cursor, Integrator, Shared};

/// Bars `j..end` of chunk `ch` by pairs; returns the first bar left for `bar::bar_one` (the
/// last one of an odd count; `j` itself where no SIMD kernel is built). The contract of
/// `solver::view`, with `ch.b0 <= j <= end <= ch.b1`, bars taken in order.
#[inline(always)]
pub(super) fn bar_pairs(ch: &Chunk, sh: Shared, cur: &mut Cursor, j: usize, end: usize) -> usize {
    debug_assert!(ch.b0 <= j && j <= end && end <= ch.b1);
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE2 is part of x86-64; `Solver::shared` checked that the chunk's bars, nodes,
    // halo slots, tiles and ring lie within the view's arrays, and the chunk touches only its
    // own (the contract of `solver::view`).
    return unsafe { sse2::bar_pairs(ch, sh, cur, j, end) };
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = (ch, sh, cur, end);
        j
    }
}

/// Central differences for a node with no constrained component: returns `Σ v_mid²` and
/// `Σ v_old·v_new` over its components.
#[inline(always)]
pub(super) fn integrate_free(
    k: Integrator,
    x: &mut [f64; 3],
    v: &mut [f64; 3],
    f: [f64; 3],
    inv_m: f64,
) -> (f64, f64) {
    #[cfg(target_arch = "x86_64")]
    return sse2::integrate_free(k, x, v, f, inv_m);
    #[cfg(not(target_arch = "x86_64"))]
    scalar::integrate_free(k, x, v, f, inv_m)
}

/// The scalar central differences, the reference of the SSE2 kernel (and the kernel where
/// there is none).
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
mod scalar {
    use crate::solver::view::Integrator;

    /// Central differences for a node with no constrained component: returns `Σ v_mid²` and
    /// `Σ v_old·v_new` over its components.
    #[inline(always)]
    pub(super) fn integrate_free(
        k: Integrator,
        x: &mut [f64; 3],
        v: &mut [f64; 3],
        f: [f64; 3],
        inv_m: f64,
    ) -> (f64, f64) {
        let vo = *v;
        let vn: [f64; 3] = std::array::from_fn(|c| k.a1 * vo[c] + k.a2 * f[c] * inv_m);
        let vm: [f64; 3] = std::array::from_fn(|c| 0.5 * (vo[c] + vn[c]));
        *v = vn;
        x[0] += k.dt * vn[0];
        x[1] += k.dt * vn[1];
        x[2] += k.dt * vn[2];
        (
            vm[0] * vm[0] + vm[1] * vm[1] + vm[2] * vm[2],
            vo[0] * vn[0] + vo[1] * vn[1] + vo[2] * vn[2],
        )
    }
}
