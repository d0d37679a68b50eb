//! One bar at a time through the sweep: its strain, its force by the bilinear law (theory.md
//! §4, Fig. 1c, via [`crate::material::bilinear_force`]), its stiffness-proportional damping
//! force (§3), its largest strain, elastic, damage energy and damping dissipation (§6), and
//! its force into its two nodes.

use super::chunk::Chunk;
use super::view::{ChunkSums, Cursor, Shared};
use crate::material::{bilinear_force, damage_energy, elastic_energy};
use crate::model::cut::TILE;
use crate::model::Model;

/// Bar `j` of a chunk: strain, force (elastic, or the bilinear law out of line past the
/// critical strain), largest strain, energies; its force into its nodes. The contract of
/// [`super::view`], with `ch.b0 <= j < ch.b1`, bars taken in order.
#[inline(always)]
pub(super) fn bar_one<const MEASURE: bool>(
    m: &Model,
    ch: &Chunk,
    sh: Shared,
    cur: &mut Cursor,
    j: usize,
) {
    let (a, c) = sh.bar(j);
    let pa = sh.x(a);
    let pc = sh.x(c);
    let d = [pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]];
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let inv_len = 1.0 / len;
    let eps = len * sh.inv_l0(j) - 1.0;
    let emo = sh.max_strain(j);
    let em = if eps > emo { eps } else { emo };
    sh.set_max_strain(j, em);
    // the bilinear law below the critical strain (`bilinear_force`'s first branch)
    let mut f = sh.ea(j) * eps;
    if em > sh.critical_strain(j) {
        f = soft_bar::<MEASURE>(ch, sh, &mut cur.sums, j, eps, em, emo);
    }
    if MEASURE {
        cur.sums.elastic += elastic_energy(f, eps, sh.l0(j));
    }
    if m.stiffness_damping > 0.0 {
        f += viscous_force(m, sh, &mut cur.sums, j, a, c, d, inv_len, em);
    }
    let s = f * inv_len;
    let g = [s * d[0], s * d[1], s * d[2]];
    if a != cur.node {
        cur.flush(&sh);
        cur.node = a;
    }
    cur.fa[0] += g[0];
    cur.fa[1] += g[1];
    cur.fa[2] += g[2];
    if c < cur.n1 {
        sh.ring_sub(cur.ring_slot(c), g);
    } else {
        sh.set_halo(cur.slot, g);
        cur.slot += 1;
    }
}

/// The stiffness-proportional damping force of bar `j` (N, along it): `β·k·EA·ε̇`, with the
/// strain rate `ε̇` from its nodes' velocities of the half step before, `v_{n−½}` (the sweep
/// has not yet integrated them), and `k` its secant stiffness over the elastic one — 1 until
/// the critical strain, `ε_p·(ε_r − ε_m)/(ε_m·(ε_r − ε_p))` while it softens, 0 once broken —
/// so that a crack transmits no viscous force. Adds its dissipation `F·ℓ̇·Δt` to `sums`. As
/// [`bar_one`]: both nodes' velocities are read before either is integrated.
#[inline]
#[allow(clippy::too_many_arguments)]
fn viscous_force(
    m: &Model,
    sh: Shared,
    sums: &mut ChunkSums,
    j: usize,
    a: usize,
    c: usize,
    d: [f64; 3],
    inv_len: f64,
    em: f64,
) -> f64 {
    let (va, vc) = (sh.v(a), sh.v(c));
    let rate = (d[0] * (vc[0] - va[0]) + d[1] * (vc[1] - va[1]) + d[2] * (vc[2] - va[2])) * inv_len;
    let (ep, er) = (sh.critical_strain(j), sh.limit_strain(j));
    let k = if em <= ep {
        1.0
    } else if em >= er {
        0.0
    } else {
        ep * (er - em) / (em * (er - ep))
    };
    let f = m.stiffness_damping * k * sh.ea(j) * rate * sh.inv_l0(j);
    sums.damping += f * rate * m.time_step;
    f
}

/// A bar past its critical strain: its force by the full bilinear law, its damage energy, and
/// the event flag of its tile when its state changes. As [`bar_one`].
#[cold]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn soft_bar<const MEASURE: bool>(
    ch: &Chunk,
    sh: Shared,
    sums: &mut ChunkSums,
    b: usize,
    eps: f64,
    em: f64,
    emo: f64,
) -> f64 {
    let (ea, ep, er) = (sh.ea(b), sh.critical_strain(b), sh.limit_strain(b));
    if MEASURE {
        sums.damage += damage_energy(em, ea, ep, er, sh.l0(b));
    }
    let before = (emo > ep) as u8 + (emo >= er) as u8;
    let after = 1 + (em >= er) as u8;
    if after != before {
        sh.flag_tile(ch.tile0 + (b - ch.b0) / TILE);
    }
    bilinear_force(eps, em, ea, ep, er)
}
