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
    // SAFETY: SSE2 is part of x86-64; `Solver::check_layout` checked that the chunk's bars, nodes,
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

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use crate::solver::view::Integrator;

    /// The SSE2 central differences of a free node are bitwise the scalar ones (the same IEEE
    /// operations in the same order, so a run's result does not depend on the kernel), for
    /// positions, velocities and forces of magnitudes from 1e-6 to 1e5 and both signs.
    #[test]
    fn the_sse2_free_node_is_bitwise_the_scalar_one() {
        let k = Integrator {
            dt: 1.3e-7,
            a1: 0.99935,
            a2: 1.2999e-7,
            damping: 0.0,
        };
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let unit = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            unit * 10f64.powi((state % 12) as i32 - 6)
        };
        for _ in 0..10_000 {
            let x = [next(), next(), next()];
            let v = [next(), next(), next()];
            let f = [next(), next(), next()];
            let inv_m = next().abs() + 1e-3;
            let (mut xs, mut vs, mut xv, mut vv) = (x, v, x, v);
            let s = super::scalar::integrate_free(k, &mut xs, &mut vs, f, inv_m);
            let w = super::sse2::integrate_free(k, &mut xv, &mut vv, f, inv_m);
            let bits = |a: [f64; 3]| a.map(f64::to_bits);
            assert_eq!(bits(xs), bits(xv));
            assert_eq!(bits(vs), bits(vv));
            assert_eq!(
                (s.0.to_bits(), s.1.to_bits()),
                (w.0.to_bits(), w.1.to_bits())
            );
        }
    }
}
