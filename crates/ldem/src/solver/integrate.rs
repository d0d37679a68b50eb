//! Central differences with mass-proportional damping (Eq. 3, theory.md §3) for the nodes
//! the sweep has passed, with their damping dissipation and kinetic energy (§6).

use super::simd;
use super::view::{Cursor, Integrator, Shared};
use super::DEFERRED;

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
/// ring slots. The contract of [`super::view`], every bar with first node below `upto` done.
#[inline(never)]
pub(super) fn integrate_to<const MEASURE: bool>(
    k: Integrator,
    sh: Shared,
    cur: &mut Cursor,
    upto: usize,
) {
    let (mut damping, mut kinetic) = (0.0, 0.0);
    let mut deferred = cur.deferred;
    for n in cur.next..upto {
        let f = sh.ring_take(cur.ring_slot(n));
        let fl = sh.node_flags(n);
        if fl & DEFERRED != 0 {
            sh.set_deferred_force(deferred, f);
            deferred += 1;
            continue;
        }
        let (mut x, mut v) = (sh.x(n), sh.v(n));
        let [inv_m, damping_mass] = sh.node_coef(n);
        let (vv, vk) = if fl == 0 {
            // free node: the three components without branches
            simd::integrate_free(k, &mut x, &mut v, f, inv_m)
        } else {
            let (sum_vm2, sum_vov, _) = integrate_masked(k, fl, &mut x, &mut v, f, inv_m);
            (sum_vm2, sum_vov)
        };
        sh.set_x(n, x);
        sh.set_v(n, v);
        damping += damping_mass * vv * k.dt;
        if MEASURE {
            kinetic += 0.5 * sh.mass(n) * vk;
        }
    }
    cur.next = upto;
    cur.deferred = deferred;
    cur.sums.damping += damping;
    if MEASURE {
        cur.sums.kinetic += kinetic;
    }
}
