//! Bar parameters and the bilinear damage law: the stiffness of normal and diagonal bars (Eqs. 1–2),
//! the equivalent fracture areas (Eqs. 7–8), the critical strain (Eq. 13), the limit-strain factor
//! (Eq. 15), the critical length (Eq. 16), and the force, stored and dissipated energy of one bar
//! (Fig. 1c, theory.md §4).

use crate::error::ModelError;
use crate::geometry::lattice::BarType;

/// Derived constants of one bar type for the perfect lattice.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct BarTypeParams {
    /// Nominal length `L_i`, m.
    pub length_m: f64,
    /// Cross-section `A_i` of an interior bar, m².
    pub area_m2: f64,
    /// Axial stiffness `E·A_i`, N.
    pub ea_n: f64,
    /// Equivalent fracture area `A_i^f`, m².
    pub fracture_area_m2: f64,
    /// Limit-strain factor `K_r = d_eq·(A_f/A)·(2/L_i)` (Eq. 15), dimensionless.
    pub kr: f64,
    /// Critical length `L_cr = 2·d_eq·(A_f/A)` (Eq. 16), m.
    pub l_cr_m: f64,
}

/// Material constants derived from `E`, `ν`, `G_f` and `d_eq` for a module length `L`.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct MaterialParams {
    /// `δ = 9ν/(4 − 8ν)`.
    pub delta: f64,
    /// `Φ = (9 + 8δ)/(18 + 24δ)`.
    pub phi: f64,
    /// Equivalent length `d_eq` (Eq. 12), m.
    pub d_eq_m: f64,
    /// Mean critical strain `ε_p = sqrt(μ(G_f)/(d_eq·E))` (Eq. 13).
    pub critical_strain_mean: f64,
    /// Normal bars.
    pub normal: BarTypeParams,
    /// Diagonal bars.
    pub diagonal: BarTypeParams,
}

/// `δ` and `Φ` of Eqs. 1–2 for a Poisson's ratio `nu`.
pub fn delta_phi(nu: f64) -> (f64, f64) {
    let delta = 9.0 * nu / (4.0 - 8.0 * nu);
    let phi = (9.0 + 8.0 * delta) / (18.0 + 24.0 * delta);
    (delta, phi)
}

impl MaterialParams {
    /// Derives every constant of theory.md §2 and §4. `d_eq` in m, `young` in Pa, `g_f` in N/m.
    pub fn new(module_length: f64, young: f64, nu: f64, g_f: f64, d_eq: f64) -> Self {
        let l = module_length;
        let (delta, phi) = delta_phi(nu);
        let a_l = phi * l * l;
        let a_d = 2.0 / 3f64.sqrt() * delta * phi * l * l;
        let af_l = 3.0 / 22.0 * l * l;
        let af_d = 4.0 / 22.0 * l * l;
        let kind = |len: f64, a: f64, af: f64| {
            let l_cr = 2.0 * d_eq * af / a;
            BarTypeParams {
                length_m: len,
                area_m2: a,
                ea_n: young * a,
                fracture_area_m2: af,
                kr: l_cr / len,
                l_cr_m: l_cr,
            }
        };
        MaterialParams {
            delta,
            phi,
            d_eq_m: d_eq,
            critical_strain_mean: (g_f / (d_eq * young)).sqrt(),
            normal: kind(l, a_l, af_l),
            diagonal: kind(0.5 * 3f64.sqrt() * l, a_d, af_d),
        }
    }

    /// The constants of one bar type.
    pub fn of(&self, t: BarType) -> &BarTypeParams {
        match t {
            BarType::Normal => &self.normal,
            BarType::Diagonal => &self.diagonal,
        }
    }

    /// Refuses a model whose `K_r < 1` for some bar type (Eq. 16), naming `L_cr` and `L`.
    pub fn check_stability(&self, module_length: f64) -> Result<(), ModelError> {
        for t in [BarType::Normal, BarType::Diagonal] {
            let p = self.of(t);
            if p.kr < 1.0 {
                return Err(ModelError::Unstable(format!(
                    "K_r = {:.3} < 1 for {} bars: their length {:.4e} m exceeds L_cr = {:.4e} m \
                     (module length L = {:.4e} m, d_eq = {:.4e} m); use a module length of at most \
                     {:.4e} m or a larger d_eq (a smaller critical strain)",
                    p.kr,
                    t.name(),
                    p.length_m,
                    p.l_cr_m,
                    module_length,
                    self.d_eq_m,
                    module_length * p.kr.min(1.0),
                )));
            }
        }
        Ok(())
    }
}

/// The bilinear law of one bar: returns the axial force (N, tension positive) for the strain
/// `strain` given the largest tensile strain reached so far `max_strain` (already updated with
/// `strain`), the stiffness `ea`, the critical strain `critical_strain` and the limit strain
/// `limit_strain = K_r·ε_p`. Compression is elastic, also for damaged or broken bars; unloading
/// and reloading follow the secant to the origin.
#[inline(always)]
pub fn bilinear_force(
    strain: f64,
    max_strain: f64,
    ea: f64,
    critical_strain: f64,
    limit_strain: f64,
) -> f64 {
    if strain <= 0.0 || max_strain <= critical_strain {
        ea * strain
    } else if max_strain >= limit_strain {
        0.0
    } else {
        envelope_force(max_strain, ea, critical_strain, limit_strain) * (strain / max_strain)
    }
}

/// The softening envelope `E·A·ε_p·(ε_r − ε)/(ε_r − ε_p)` at a strain between `ε_p` and `ε_r`.
#[inline(always)]
pub fn envelope_force(max_strain: f64, ea: f64, critical_strain: f64, limit_strain: f64) -> f64 {
    ea * critical_strain * (limit_strain - max_strain) / (limit_strain - critical_strain)
}

/// Energy dissipated by damage in one bar of initial length `l0` (J): the area between the
/// loading path and the current secant, `½·ℓ0·ε_p·(E·A·ε_max − F_env(ε_max))`; it is
/// `½·E·A·ε_p·ε_r·ℓ0 = G_f·A_f` at rupture.
#[inline(always)]
pub fn damage_energy(
    max_strain: f64,
    ea: f64,
    critical_strain: f64,
    limit_strain: f64,
    l0: f64,
) -> f64 {
    if max_strain <= critical_strain {
        0.0
    } else {
        let m = max_strain.min(limit_strain);
        0.5 * l0 * critical_strain * (ea * m - envelope_force(m, ea, critical_strain, limit_strain))
    }
}

/// Elastic energy stored in one bar, `½·F·ε·ℓ0` (J).
#[inline(always)]
pub fn elastic_energy(force: f64, strain: f64, l0: f64) -> f64 {
    0.5 * force * strain * l0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 2 of the paper (Brazilian disk): L_cr = 0.0710 m and K_r(normal) = 18.94 from
    /// the formulas of theory.md; 0.5 % is the rounding of the four printed digits.
    #[test]
    fn brazilian_table2_derived_parameters() {
        let (e, gf, eps) = (30e9, 90.0, 0.169706e-3);
        let d_eq = gf / (e * eps * eps);
        let p = MaterialParams::new(3.75e-3, e, 0.25, gf, d_eq);
        assert!(
            (p.normal.l_cr_m / 0.0710 - 1.0).abs() < 5e-3,
            "{}",
            p.normal.l_cr_m
        );
        assert!((p.normal.kr / 18.94 - 1.0).abs() < 5e-3, "{}", p.normal.kr);
        assert!((p.critical_strain_mean / eps - 1.0).abs() < 1e-12);
        // At nu = 0.25: delta = 1.125, Phi = 0.4 exactly (theory.md §2).
        assert!((p.delta - 1.125).abs() < 1e-15 && (p.phi - 0.4).abs() < 1e-15);
        assert!(p.check_stability(3.75e-3).is_ok());
    }

    /// A model with K_r < 1 is refused with a message naming L_cr and the module length.
    #[test]
    fn kr_below_one_is_refused() {
        let p = MaterialParams::new(0.2, 30e9, 0.25, 90.0, 0.1);
        let msg = p.check_stability(0.2).unwrap_err().to_string();
        assert!(
            msg.contains("L_cr") && msg.contains("module length"),
            "{msg}"
        );
    }

    /// One bar through loading, softening, unloading, reloading, rupture and compression follows
    /// the law exactly (to rounding, 1e-12 relative), and dissipates G_f·A_f at rupture to 1e-9.
    #[test]
    fn one_bar_follows_the_bilinear_law() {
        let (l, e, gf) = (5e-3, 30e9, 90.0);
        let d_eq = 0.05;
        let p = MaterialParams::new(l, e, 0.25, gf, d_eq);
        let b = p.normal;
        let ep = p.critical_strain_mean;
        let er = b.kr * ep;
        let ea = b.ea_n;
        let path = [
            0.5 * ep,
            ep,
            0.5 * (ep + er),
            0.25 * (ep + er),
            0.0,
            -2.0 * ep,
            0.4 * (ep + er),
            0.5 * (ep + er),
            0.8 * er,
            1.01 * er,
            0.5 * er,
            -ep,
        ];
        // The law from its corner points alone: the envelope through (0, 0), the peak
        // (ε_p, E·A·ε_p) and the end (ε_r, 0), zero beyond; unloading on the secant to the
        // origin from the envelope at the largest strain; compression elastic.
        let envelope = [[0.0, 0.0], [ep, ea * ep], [er, 0.0]];
        let mut emax = 0.0f64;
        for &eps in &path {
            emax = emax.max(eps);
            let f = bilinear_force(eps, emax, ea, ep, er);
            let expected = if eps <= 0.0 {
                ea * eps
            } else {
                crate::deck::interpolate(&envelope, emax) / emax * eps
            };
            assert!(
                (f - expected).abs() <= 1e-12 * ea * ep,
                "eps {eps}: {f} vs {expected}"
            );
        }
        // Rupture energy equals G_f·A_f.
        let d = damage_energy(emax, ea, ep, er, l);
        let gfa = gf * b.fracture_area_m2;
        assert!((d / gfa - 1.0).abs() < 1e-9, "{d} vs {gfa}");
        // Numerical integral of the loading path to rupture equals the closed form (1e-6: the
        // trapezoid rule on 1e5 panels of a piecewise-linear curve with one kink).
        let n = 100_000;
        let mut w = 0.0;
        let (mut prev_f, mut prev_e, mut m) = (0.0, 0.0, 0.0f64);
        for i in 1..=n {
            let eps = er * i as f64 / n as f64;
            m = m.max(eps);
            let f = bilinear_force(eps, m, ea, ep, er);
            w += 0.5 * (f + prev_f) * (eps - prev_e) * l;
            prev_f = f;
            prev_e = eps;
        }
        assert!((w / gfa - 1.0).abs() < 1e-6, "{w} vs {gfa}");
        // Part-way: stored + dissipated = work done on the loading path.
        let mid = 0.5 * (ep + er);
        let fm = bilinear_force(mid, mid, ea, ep, er);
        let work = 0.5 * ea * ep * ep * l + 0.5 * (ea * ep + fm) * (mid - ep) * l;
        let sum = elastic_energy(fm, mid, l) + damage_energy(mid, ea, ep, er, l);
        assert!((sum / work - 1.0).abs() < 1e-12);
    }
}
