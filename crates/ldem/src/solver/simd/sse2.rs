//! The bars two at a time with SSE2 (part of x86-64, so always there): the strain, elastic
//! force and bilinear law (theory.md §4) of `solver::bar` and the central differences of a
//! free node (Eq. 3) of `solver::integrate`, the same operations lane by lane.

use crate::model::cut::TILE;
use crate::solver::chunk::Chunk;
use crate::solver::view::{Cursor, Integrator, Shared};
use std::arch::x86_64::*;

/// The central differences of a free node (`super::scalar::integrate_free`) with the x and y
/// components in one register: the same operations.
#[inline(always)]
pub(super) fn integrate_free(
    k: Integrator,
    x: &mut [f64; 3],
    v: &mut [f64; 3],
    f: [f64; 3],
    inv_m: f64,
) -> (f64, f64) {
    // SAFETY: SSE2 is part of x86-64; the loads and stores stay within the arrays.
    unsafe {
        let (a1, a2, dt, im) = (
            _mm_set1_pd(k.a1),
            _mm_set1_pd(k.a2),
            _mm_set1_pd(k.dt),
            _mm_set1_pd(inv_m),
        );
        let half = _mm_set1_pd(0.5);
        let vo_xy = _mm_loadu_pd(v.as_ptr());
        let vo_z = _mm_load_sd(v.as_ptr().add(2));
        let f_xy = _mm_loadu_pd(f.as_ptr());
        let f_z = _mm_load_sd(f.as_ptr().add(2));
        let vn_xy = _mm_add_pd(_mm_mul_pd(a1, vo_xy), _mm_mul_pd(_mm_mul_pd(a2, f_xy), im));
        let vn_z = _mm_add_sd(_mm_mul_sd(a1, vo_z), _mm_mul_sd(_mm_mul_sd(a2, f_z), im));
        let vm_xy = _mm_mul_pd(half, _mm_add_pd(vo_xy, vn_xy));
        let vm_z = _mm_mul_sd(half, _mm_add_sd(vo_z, vn_z));
        _mm_storeu_pd(v.as_mut_ptr(), vn_xy);
        _mm_store_sd(v.as_mut_ptr().add(2), vn_z);
        let x_xy = _mm_add_pd(_mm_loadu_pd(x.as_ptr()), _mm_mul_pd(dt, vn_xy));
        let x_z = _mm_add_sd(_mm_load_sd(x.as_ptr().add(2)), _mm_mul_sd(dt, vn_z));
        _mm_storeu_pd(x.as_mut_ptr(), x_xy);
        _mm_store_sd(x.as_mut_ptr().add(2), x_z);
        let sum3 = |xy: __m128d, z: __m128d| {
            let hi = _mm_unpackhi_pd(xy, xy);
            _mm_cvtsd_f64(_mm_add_sd(_mm_add_sd(xy, hi), z))
        };
        (
            sum3(_mm_mul_pd(vm_xy, vm_xy), _mm_mul_sd(vm_z, vm_z)),
            sum3(_mm_mul_pd(vo_xy, vn_xy), _mm_mul_sd(vo_z, vn_z)),
        )
    }
}

/// The forces of bars `j, j + 1` by the full bilinear law (`bilinear_force`, the same
/// operations lane by lane), given their elastic forces `f`, strains, largest strains and
/// largest strains before this step; flags their tile when a bar's state changes.
///
/// # Safety
/// As [`bar_pairs`], `j` and `j + 1` bars of chunk `ch`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
unsafe fn soft_pair(
    ch: &Chunk,
    sh: Shared,
    j: usize,
    f: __m128d,
    eps: __m128d,
    em: __m128d,
    emo: __m128d,
    ea: __m128d,
    ep: __m128d,
) -> __m128d {
    // SAFETY: the contract in this function's `# Safety` section, which its callers keep.
    unsafe {
        let er = _mm_loadu_pd(sh.limit_strain.add(j));
        // envelope_force(em) · (eps / em)
        let env = _mm_div_pd(
            _mm_mul_pd(_mm_mul_pd(ea, ep), _mm_sub_pd(er, em)),
            _mm_sub_pd(er, ep),
        );
        let fs = _mm_mul_pd(env, _mm_div_pd(eps, em));
        let linear = _mm_or_pd(_mm_cmple_pd(eps, _mm_setzero_pd()), _mm_cmple_pd(em, ep));
        let broken = _mm_cmpge_pd(em, er);
        let f = _mm_or_pd(
            _mm_and_pd(linear, f),
            _mm_andnot_pd(linear, _mm_andnot_pd(broken, fs)),
        );
        let changed = _mm_movemask_pd(_mm_or_pd(
            _mm_xor_pd(_mm_cmpgt_pd(emo, ep), _mm_cmpgt_pd(em, ep)),
            _mm_xor_pd(_mm_cmpge_pd(emo, er), broken),
        ));
        if changed != 0 {
            for l in 0..2 {
                if changed & (1 << l) != 0 {
                    *sh.tile_flags.add(ch.tile0 + (j + l - ch.b0) / TILE) = 1;
                }
            }
        }
        f
    }
}

/// Bars `j..end` of a chunk by pairs; returns the first bar left (the last one of an odd
/// count). The same arithmetic as `bar::bar_one` without energies, two bars per instruction.
///
/// # Safety
/// The contract of `solver::view`, with `ch.b0 <= j <= end <= ch.b1`, bars taken in order.
#[inline(always)]
pub(super) unsafe fn bar_pairs(
    ch: &Chunk,
    sh: Shared,
    cur: &mut Cursor,
    mut j: usize,
    end: usize,
) -> usize {
    // SAFETY: the contract in this function's `# Safety` section, which its callers keep.
    unsafe {
        // base pointers in registers: the compiler cannot tell that the stores below leave
        // the model alone
        let x = sh.x as *const f64;
        let ring = sh.rings.add(cur.ring0) as *mut f64;
        let (bn, il0p, eap, epp) = (sh.bar_nodes, sh.inv_l0, sh.ea, sh.critical_strain);
        let (msp, halo) = (sh.max_strain, sh.halo as *mut f64);
        let mask = cur.mask;
        let one = _mm_set1_pd(1.0);
        let n1 = ch.n1;
        let mut node = cur.node;
        let mut slot = cur.slot;
        let mut fa_xy = _mm_loadu_pd(cur.fa.as_ptr());
        let mut fa_z = _mm_load_sd(cur.fa.as_ptr().add(2));
        while j + 2 <= end {
            let e = bn.add(j);
            let [a0, c0] = *e;
            let [a1, c1] = *e.add(1);
            let (pa0, pc0) = (x.add(3 * a0 as usize), x.add(3 * c0 as usize));
            let (pa1, pc1) = (x.add(3 * a1 as usize), x.add(3 * c1 as usize));
            let d0xy = _mm_sub_pd(_mm_loadu_pd(pc0), _mm_loadu_pd(pa0));
            let d0z = _mm_sub_sd(_mm_load_sd(pc0.add(2)), _mm_load_sd(pa0.add(2)));
            let d1xy = _mm_sub_pd(_mm_loadu_pd(pc1), _mm_loadu_pd(pa1));
            let d1z = _mm_sub_sd(_mm_load_sd(pc1.add(2)), _mm_load_sd(pa1.add(2)));
            let dx = _mm_unpacklo_pd(d0xy, d1xy);
            let dy = _mm_unpackhi_pd(d0xy, d1xy);
            let dz = _mm_unpacklo_pd(d0z, d1z);
            let dd = _mm_add_pd(
                _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)),
                _mm_mul_pd(dz, dz),
            );
            let len = _mm_sqrt_pd(dd);
            let inv_len = _mm_div_pd(one, len);
            let eps = _mm_sub_pd(_mm_mul_pd(len, _mm_loadu_pd(il0p.add(j))), one);
            let ms = msp.add(j);
            let emo = _mm_loadu_pd(ms);
            // eps > emo ? eps : emo, lane by lane, as `bar_one`
            let em = _mm_max_pd(eps, emo);
            _mm_storeu_pd(ms, em);
            let ea = _mm_loadu_pd(eap.add(j));
            let mut f = _mm_mul_pd(ea, eps);
            let ep = _mm_loadu_pd(epp.add(j));
            let soft = _mm_movemask_pd(_mm_cmpgt_pd(em, ep));
            if soft != 0 {
                f = soft_pair(ch, sh, j, f, eps, em, emo, ea, ep);
            }
            let s = _mm_mul_pd(f, inv_len);
            let (fx, fy, fz) = (_mm_mul_pd(s, dx), _mm_mul_pd(s, dy), _mm_mul_pd(s, dz));
            let g0xy = _mm_unpacklo_pd(fx, fy);
            let g1xy = _mm_unpackhi_pd(fx, fy);
            let g1z = _mm_unpackhi_pd(fz, fz);
            for (a, c, gxy, gz) in [(a0, c0, g0xy, fz), (a1, c1, g1xy, g1z)] {
                let (a, c) = (a as usize, c as usize);
                if a != node {
                    // flush the running sum of the previous first node
                    let t = ring.add(3 * (node & mask));
                    _mm_storeu_pd(t, _mm_add_pd(_mm_loadu_pd(t), fa_xy));
                    _mm_store_sd(t.add(2), _mm_add_sd(_mm_load_sd(t.add(2)), fa_z));
                    node = a;
                    fa_xy = _mm_setzero_pd();
                    fa_z = _mm_setzero_pd();
                }
                fa_xy = _mm_add_pd(fa_xy, gxy);
                fa_z = _mm_add_sd(fa_z, gz);
                if c < n1 {
                    let t = ring.add(3 * (c & mask));
                    _mm_storeu_pd(t, _mm_sub_pd(_mm_loadu_pd(t), gxy));
                    _mm_store_sd(t.add(2), _mm_sub_sd(_mm_load_sd(t.add(2)), gz));
                } else {
                    let t = halo.add(3 * slot);
                    _mm_storeu_pd(t, gxy);
                    _mm_store_sd(t.add(2), gz);
                    slot += 1;
                }
            }
            j += 2;
        }
        cur.node = node;
        cur.slot = slot;
        _mm_storeu_pd(cur.fa.as_mut_ptr(), fa_xy);
        _mm_store_sd(cur.fa.as_mut_ptr().add(2), fa_z);
        j
    }
}
