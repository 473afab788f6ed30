//! What a picture of the crawler shows, shared by every view of a run (the Foxglove scene of
//! `record::scene` and the browser explorer in web/): the strain colour scale, the ratchet
//! ridges as drawn and the length scale of the wall-shear arrows. One place, so that the two
//! views colour the same strain the same way and draw the same shear as the same arrow.

/// Spacing of the ratchet ridges along the channel w \[m\] (docs/model.md §10: 3 mm).
pub const RIDGE_SPACING_M: f64 = 3e-3;
/// Height of the ratchet ridges \[m\] (docs/model.md §10: 0.8 mm); the wall is drawn at
/// R + RIDGE_HEIGHT_M, the ridge tips at the channel radius R.
pub const RIDGE_HEIGHT_M: f64 = 0.8e-3;

/// Length of a wall-shear arrow per unit wall shear stress \[m/Pa\]: 1 mm per 100 kPa
/// (docs/foxglove.md, docs/web.md). The arrows of the Foxglove scene and of the browser
/// explorer point along +x where the wall pushes the gel forward (`wall_shear_pa` > 0).
pub const SHEAR_ARROW_M_PER_PA: f64 = 1e-8;

/// The strain colour scale: blue at `lo` (the hot, collapsed equilibrium strain), white at zero
/// strain (the reference state), red at `hi` (the cold, swollen equilibrium strain); linear in
/// between and clamped outside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrainScale {
    pub lo: f64,
    pub hi: f64,
}

impl StrainScale {
    /// From the equilibrium strains; falls back to +-0.25 on a side that does not straddle zero.
    pub fn new(eps_collapsed: f64, eps_swollen: f64) -> StrainScale {
        let lo = if eps_collapsed.is_finite() && eps_collapsed < -1e-6 {
            eps_collapsed
        } else {
            -0.25
        };
        let hi = if eps_swollen.is_finite() && eps_swollen > 1e-6 {
            eps_swollen
        } else {
            0.25
        };
        StrainScale { lo, hi }
    }

    /// RGBA of a strain.
    pub fn colour(&self, eps: f64) -> [f64; 4] {
        if eps >= 0.0 {
            let f = (eps / self.hi).clamp(0.0, 1.0);
            [1.0, 1.0 - 0.85 * f, 1.0 - 0.85 * f, 1.0]
        } else {
            let f = (eps / self.lo).clamp(0.0, 1.0);
            [1.0 - 0.85 * f, 1.0 - 0.6 * f, 1.0, 1.0]
        }
    }
}
