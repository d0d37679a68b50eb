//! Central differences with mass-proportional damping (Eq. 3, theory.md §3) for the nodes
//! the sweep has passed, with their damping dissipation and kinetic energy (§6).

#[cfg(target_arch = "x86_64")]
use super::sse2;
use super::view::{Cursor, Integrator, Shared};
use super::DEFERRED;
use crate::model::Model;

/// Central differences for a node with no constrained component: returns `Σ v_mid²` and
/// `Σ v_old·v_new` over its components.
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
#[inline(always)]
fn integrate_free(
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

/// Central differences for the components of a node whose bit in `constrained` is clear (the
/// others are left alone): returns `Σ v_mid²`, `Σ v_old·v_new` and each component's `v_mid`
/// (0 for a constrained one).
#[inline(always)]
pub(super) fn integrate_masked(
    k: Integrator,
    constrained: u8,
    x: &mut [f64; 3],
    v: &mut [f64; 3],
    f: [f64; 3],
    inv_m: f64,
) -> (f64, f64, [f64; 3]) {
    let (mut vv, mut vk, mut vm) = (0.0, 0.0, [0.0; 3]);
    for c in 0..3 {
        if constrained & (1 << c) != 0 {
            continue;
        }
        let v_old = v[c];
        let v_new = k.a1 * v_old + k.a2 * f[c] * inv_m;
        let v_mid = 0.5 * (v_old + v_new);
        v[c] = v_new;
        x[c] += k.dt * v_new;
        vv += v_mid * v_mid;
        vk += v_old * v_new;
        vm[c] = v_mid;
    }
    (vv, vk, vm)
}

/// Integrates the nodes `cur.next..upto` of the chunk (the sweep is past them): central
/// differences, or for a deferred node its force so far into `deferred_force`; clears their
/// ring slots.
///
/// # Safety
/// The contract of [`super::view`], every bar with first node below `upto` done.
#[inline(never)]
pub(super) unsafe fn integrate_to<const MEASURE: bool>(
    m: &Model,
    flags: &[u8],
    k: Integrator,
    sh: Shared,
    cur: &mut Cursor,
    upto: usize,
) {
    let (mut damping, mut kinetic) = (0.0, 0.0);
    let (ring, mask, mut deferred) = (cur.ring, cur.mask, cur.deferred);
    let fp = flags.as_ptr();
    for n in cur.next..upto {
        let slot = &mut *ring.add(n & mask);
        let f = *slot;
        *slot = [0.0; 3];
        let fl = *fp.add(n);
        if fl & DEFERRED != 0 {
            *sh.deferred_force.add(deferred) = f;
            deferred += 1;
            continue;
        }
        let (x, v) = (&mut *sh.x.add(n), &mut *sh.v.add(n));
        let [inv_m, damping_mass] = *sh.node_coef.add(n);
        let (vv, vk) = if fl == 0 {
            // free node: the three components without branches
            #[cfg(target_arch = "x86_64")]
            let sums = sse2::integrate_free(k, x, v, f, inv_m);
            #[cfg(not(target_arch = "x86_64"))]
            let sums = integrate_free(k, x, v, f, inv_m);
            sums
        } else {
            let (sum_vm2, sum_vov, _) = integrate_masked(k, fl, x, v, f, inv_m);
            (sum_vm2, sum_vov)
        };
        damping += damping_mass * vv * k.dt;
        if MEASURE {
            kinetic += 0.5 * *m.mass.get_unchecked(n) * vk;
        }
    }
    cur.next = upto;
    cur.deferred = deferred;
    cur.sums.damping += damping;
    if MEASURE {
        cur.sums.kinetic += kinetic;
    }
}
