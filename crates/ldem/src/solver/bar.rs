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
/// critical strain), largest strain, energies; its force into its nodes.
///
/// # Safety
/// The contract of [`super::view`], with `ch.b0 <= j < ch.b1`, bars taken in order.
#[inline(always)]
pub(super) unsafe fn bar_one<const MEASURE: bool>(
    m: &Model,
    ch: &Chunk,
    sh: Shared,
    cur: &mut Cursor,
    j: usize,
) {
    let [a, c] = *m.bar_nodes.get_unchecked(j);
    let (a, c) = (a as usize, c as usize);
    let pa = *sh.x.add(a);
    let pc = *sh.x.add(c);
    let d = [pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]];
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let inv_len = 1.0 / len;
    let eps = len * *m.inv_l0.get_unchecked(j) - 1.0;
    let ms = sh.max_strain.add(j);
    let emo = *ms;
    let em = if eps > emo { eps } else { emo };
    *ms = em;
    // the bilinear law below the critical strain (`bilinear_force`'s first branch)
    let mut f = *m.ea.get_unchecked(j) * eps;
    if em > *m.critical_strain.get_unchecked(j) {
        f = soft_bar::<MEASURE>(m, ch, sh, &mut cur.sums, j, eps, em, emo);
    }
    if MEASURE {
        cur.sums.elastic += elastic_energy(f, eps, *m.l0.get_unchecked(j));
    }
    if m.stiffness_damping > 0.0 {
        f += viscous_force(m, sh, &mut cur.sums, j, a, c, d, inv_len, em);
    }
    let s = f * inv_len;
    let g = [s * d[0], s * d[1], s * d[2]];
    if a != cur.node {
        cur.flush();
        cur.node = a;
    }
    cur.fa[0] += g[0];
    cur.fa[1] += g[1];
    cur.fa[2] += g[2];
    if c < cur.n1 {
        let t = &mut *cur.ring.add(c & cur.mask);
        t[0] -= g[0];
        t[1] -= g[1];
        t[2] -= g[2];
    } else {
        *sh.halo.add(cur.slot) = g;
        cur.slot += 1;
    }
}

/// The stiffness-proportional damping force of bar `j` (N, along it): `β·k·EA·ε̇`, with the
/// strain rate `ε̇` from its nodes' velocities of the half step before, `v_{n−½}` (the sweep
/// has not yet integrated them), and `k` its secant stiffness over the elastic one — 1 until
/// the critical strain, `ε_p·(ε_r − ε_m)/(ε_m·(ε_r − ε_p))` while it softens, 0 once broken —
/// so that a crack transmits no viscous force. Adds its dissipation `F·ℓ̇·Δt` to `sums`.
///
/// # Safety
/// As [`bar_one`]: both nodes' velocities are read before either is integrated.
#[inline]
#[allow(clippy::too_many_arguments)]
unsafe fn viscous_force(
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
    let (va, vc) = (*sh.v.add(a), *sh.v.add(c));
    let rate = (d[0] * (vc[0] - va[0]) + d[1] * (vc[1] - va[1]) + d[2] * (vc[2] - va[2])) * inv_len;
    let (ep, er) = (
        *m.critical_strain.get_unchecked(j),
        *m.limit_strain.get_unchecked(j),
    );
    let k = if em <= ep {
        1.0
    } else if em >= er {
        0.0
    } else {
        ep * (er - em) / (em * (er - ep))
    };
    let f = m.stiffness_damping * k * *m.ea.get_unchecked(j) * rate * *m.inv_l0.get_unchecked(j);
    sums.damping += f * rate * m.time_step;
    f
}

/// A bar past its critical strain: its force by the full bilinear law, its damage energy, and
/// the event flag of its tile when its state changes.
///
/// # Safety
/// As [`bar_one`].
#[cold]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
unsafe fn soft_bar<const MEASURE: bool>(
    m: &Model,
    ch: &Chunk,
    sh: Shared,
    sums: &mut ChunkSums,
    b: usize,
    eps: f64,
    em: f64,
    emo: f64,
) -> f64 {
    let (ea, ep, er) = (
        *m.ea.get_unchecked(b),
        *m.critical_strain.get_unchecked(b),
        *m.limit_strain.get_unchecked(b),
    );
    if MEASURE {
        sums.damage += damage_energy(em, ea, ep, er, *m.l0.get_unchecked(b));
    }
    let before = (emo > ep) as u8 + (emo >= er) as u8;
    let after = 1 + (em >= er) as u8;
    if after != before {
        *sh.tile_flags.add(ch.tile0 + (b - ch.b0) / TILE) = 1;
    }
    bilinear_force(eps, em, ea, ep, er)
}
