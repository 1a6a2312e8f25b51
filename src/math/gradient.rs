//! The gradient function ω(q, f, p) in the canonical reading of the paper's
//! Listing 1 (see `docs/gradient.md`).
//!
//! ```text
//! ω(i) = (floor(x) + ramp(fract(x))) / q,  x = clamp(i, 0, 1)^p · q
//! ramp(m) = max(m − f, 0) / (1 − f)   for f < 1,   0 for f = 1
//! ```
//!
//! `q = 0` means "no quantisation": ω(i) = clamp(i, 0, 1)^p. The GLSL twin
//! of these functions lives in `shaders/gradient.glsl`; keep them in step.

/// Which formula evaluates ω.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Formula {
    /// The canonical reading above.
    #[default]
    Canonical,
    /// The paper's Listing 1 exactly as printed, for comparison only.
    PaperListing,
}

/// Parameters of the gradient function, validated by [`GradientParams::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GradientParams {
    /// Number of bands; 0 disables quantisation.
    pub q: u32,
    /// Fade step in [0, 1]: the fraction of each band that stays flat.
    pub f: f64,
    /// Exponent applied to the input, > 0.
    pub p: f64,
    pub formula: Formula,
}

/// The largest band count accepted: beyond it f32 band edges are closer
/// together than one 8-bit output step is wide, so more bands show nothing.
pub const MAX_BANDS: u32 = 65_535;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum GradientError {
    #[error("q = {0} is out of range: expected a whole number of bands in 0..={MAX_BANDS} (0 = no quantisation)")]
    Bands(f64),
    #[error("f = {0} is out of range: expected 0 <= f <= 1")]
    Fade(f64),
    #[error("p = {0} is out of range: expected a finite exponent > 0")]
    Power(f64),
}

impl GradientParams {
    /// A plain linear gradient: no bands, exponent 1.
    pub const LINEAR: Self = Self {
        q: 0,
        f: 0.0,
        p: 1.0,
        formula: Formula::Canonical,
    };

    /// Checks every parameter; `q` comes in as a number so that a style file's
    /// `2.5` or `-1` can be rejected with the value the user wrote.
    pub fn new(q: f64, f: f64, p: f64) -> Result<Self, GradientError> {
        Ok(Self {
            q: Self::check_bands(q)?,
            f: Self::check_fade(f)?,
            p: Self::check_power(p)?,
            formula: Formula::Canonical,
        })
    }

    /// The band count alone (a style file's `q` is checked where it is read).
    pub fn check_bands(q: f64) -> Result<u32, GradientError> {
        if !(q.is_finite() && q >= 0.0 && q <= MAX_BANDS as f64 && q.fract() == 0.0) {
            return Err(GradientError::Bands(q));
        }
        Ok(q as u32)
    }

    pub fn check_fade(f: f64) -> Result<f64, GradientError> {
        if !(0.0..=1.0).contains(&f) {
            return Err(GradientError::Fade(f));
        }
        Ok(f)
    }

    pub fn check_power(p: f64) -> Result<f64, GradientError> {
        if !(p.is_finite() && p > 0.0) {
            return Err(GradientError::Power(p));
        }
        Ok(p)
    }
}

/// The f64 reference of ω, in the formula the parameters name.
pub fn omega_f64(i: f64, g: &GradientParams) -> f64 {
    match g.formula {
        Formula::Canonical => canonical_f64(i, g),
        Formula::PaperListing => listing_f64(i, g.q as f64, g.f, g.p),
    }
}

fn canonical_f64(i: f64, g: &GradientParams) -> f64 {
    omega_real_f64(i, g.q as f64, g.f, g.p)
}

/// The canonical ω for a real band count `q` (metric bands, whose count is
/// a length divided by the band length, `docs/beyond/bands.md`). With `q`
/// not whole the last band is partial: at i = 1, x = q lies inside band
/// ⌊q⌋, so ω(1) = (⌊q⌋ + ramp(q − ⌊q⌋)) / q: 1 for f = 0, below 1 for f > 0,
/// still the end of a non-decreasing function; for a whole `q` it is 1 as
/// before.
pub fn omega_real_f64(i: f64, q: f64, f: f64, p: f64) -> f64 {
    let c = if i.is_nan() { 0.0 } else { i.clamp(0.0, 1.0) };
    let ip = if c <= 0.0 { 0.0 } else { c.powf(p) };
    if q <= 0.0 {
        return ip;
    }
    let x = ip * q;
    let band = x.floor();
    if band >= q {
        return 1.0;
    }
    let m = x - band;
    let ramp = if f < 1.0 { (m - f).max(0.0) / (1.0 - f) } else { 0.0 };
    ((band + ramp) / q).min(1.0)
}

/// An f32 mirror of the GLSL `omega` in `shaders/gradient.glsl`, operation
/// for operation, so CPU tests can bound what the shader can do.
pub fn omega_f32(i: f32, q: f32, f: f32, p: f32) -> f32 {
    let c = if i.is_nan() { 0.0 } else { i.clamp(0.0, 1.0) };
    let ip = if c <= 0.0 { 0.0 } else { c.powf(p) };
    if q <= 0.0 {
        return ip;
    }
    let x = ip * q;
    let band = x.floor();
    if band >= q {
        return 1.0;
    }
    let m = x - band;
    let ramp = if f < 1.0 { (m - f).max(0.0) / (1.0 - f) } else { 0.0 };
    ((band + ramp) / q).min(1.0)
}

// GLSL's mod, step and mix, for the listing as printed.
fn glsl_mod(x: f64, y: f64) -> f64 {
    x - y * (x / y).floor()
}

fn step(edge: f64, x: f64) -> f64 {
    if x < edge {
        0.0
    } else {
        1.0
    }
}

/// Listing 1 of the paper exactly as printed, in f64 (see
/// `docs/accuracy.md` for what it does at the extreme cases).
pub fn listing_f64(i: f64, q: f64, f: f64, p: f64) -> f64 {
    let r = 0.5 / (q + 1.0);
    let ip = i.powf(p);
    let iq = (ip * q).floor() / q + r;
    let mf = glsl_mod(ip, 1.0 / q) * q;
    let mf = step(f, mf) * (mf - f) / (1.0 - f);
    (iq - r) * (1.0 - mf) + (iq + r) * mf
}

/// Listing 1 as printed, in f32: the mirror of `omega_paper_listing` in
/// `shaders/gradient.glsl`.
pub fn listing_f32(i: f32, q: f32, f: f32, p: f32) -> f32 {
    let r = 0.5 / (q + 1.0);
    let ip = i.powf(p);
    let iq = (ip * q).floor() / q + r;
    let y = 1.0 / q;
    let mf = (ip - y * (ip / y).floor()) * q;
    let mf = (if mf < f { 0.0 } else { 1.0 }) * (mf - f) / (1.0 - f);
    (iq - r) * (1.0 - mf) + (iq + r) * mf
}

/// Distance of the input `i` from the nearest band edge, measured in the
/// quantised coordinate `x = i^p · q` (so 0.5 is the farthest possible).
/// Where the fade step is 1 (hard bands) ω jumps by 1/q at an edge, so a
/// pixel whose input lies this close to an edge may land in either band.
pub fn band_edge_distance(i: f64, g: &GradientParams) -> f64 {
    band_edge_distance_real(i, g.q as f64, g.p)
}

/// [`band_edge_distance`] for a real band count.
pub fn band_edge_distance_real(i: f64, q: f64, p: f64) -> f64 {
    if q <= 0.0 {
        return f64::INFINITY;
    }
    let c = i.clamp(0.0, 1.0);
    let x = if c <= 0.0 { 0.0 } else { c.powf(p) } * q;
    // A partial last band ends at i = 1 without a jump: no edge there.
    (x - x.round()).abs()
}

/// Distance of the input `i` from the nearest input that lands exactly on a
/// band edge, `(k/q)^(1/p)`, in input units: what a rendered pixel's
/// coordinate error is compared with.
pub fn band_edge_input_distance(i: f64, g: &GradientParams) -> f64 {
    band_edge_input_distance_real(i, g.q as f64, g.p)
}

/// [`band_edge_input_distance`] for a real band count.
pub fn band_edge_input_distance_real(i: f64, q: f64, p: f64) -> f64 {
    if q <= 0.0 {
        return f64::INFINITY;
    }
    let c = i.clamp(0.0, 1.0);
    let k0 = (if c <= 0.0 { 0.0 } else { c.powf(p) } * q).floor();
    [k0 - 1.0, k0, k0 + 1.0, k0 + 2.0]
        .iter()
        .filter(|k| (0.0..=q).contains(*k))
        .map(|k| ((k / q).powf(1.0 / p) - i).abs())
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g(q: u32, f: f64, p: f64) -> GradientParams {
        GradientParams {
            q,
            f,
            p,
            formula: Formula::Canonical,
        }
    }

    #[test]
    fn input_distance_to_edges() {
        let p = g(4, 1.0, 1.0);
        assert!((band_edge_input_distance(0.26, &p) - 0.01).abs() < 1e-12);
        assert!((band_edge_input_distance(0.74, &p) - 0.01).abs() < 1e-12);
        let p2 = g(4, 1.0, 2.0);
        // Edges at sqrt(k/4): 0.5, 0.707.., 0.866..
        assert!((band_edge_input_distance(0.51, &p2) - 0.01).abs() < 1e-12);
        assert_eq!(band_edge_input_distance(0.3, &GradientParams::LINEAR), f64::INFINITY);
    }

    #[test]
    fn linear_without_bands() {
        for k in 0..=100 {
            let i = k as f64 / 100.0;
            assert_eq!(omega_f64(i, &GradientParams::LINEAR), i);
        }
    }

    #[test]
    fn hard_bands_at_f_one() {
        let p = g(4, 1.0, 1.0);
        assert_eq!(omega_f64(0.1, &p), 0.0);
        assert_eq!(omega_f64(0.3, &p), 0.25);
        assert_eq!(omega_f64(0.99, &p), 0.75);
        assert_eq!(omega_f64(1.0, &p), 1.0);
    }

    #[test]
    fn continuous_with_fade() {
        let p = g(5, 0.6, 1.4);
        let mut prev = 0.0;
        for k in 0..=100_000 {
            let v = omega_f64(k as f64 / 100_000.0, &p);
            assert!(v >= prev, "not monotone at {k}");
            assert!(v - prev < 1e-3, "jump at {k}: {prev} -> {v}");
            prev = v;
        }
        assert_eq!(omega_f64(1.0, &p), 1.0);
    }

    #[test]
    fn out_of_range_inputs_clamp() {
        let p = g(3, 0.5, 1.0);
        assert_eq!(omega_f64(-0.5, &p), 0.0);
        assert_eq!(omega_f64(1.5, &p), 1.0);
        assert_eq!(omega_f64(f64::NAN, &p), 0.0);
        assert_eq!(omega_f32(f32::NAN, 3.0, 0.5, 1.0), 0.0);
    }

    #[test]
    fn parameters_are_checked() {
        assert!(GradientParams::new(-1.0, 0.5, 1.0).is_err());
        assert!(GradientParams::new(2.5, 0.5, 1.0).is_err());
        assert!(GradientParams::new(3.0, 1.5, 1.0).is_err());
        assert!(GradientParams::new(3.0, f64::NAN, 1.0).is_err());
        assert!(GradientParams::new(3.0, 0.5, 0.0).is_err());
        assert!(GradientParams::new(3.0, 0.5, f64::INFINITY).is_err());
        assert_eq!(GradientParams::new(0.0, 1.0, 2.0), Ok(g(0, 1.0, 2.0)));
    }

    /// The f32 mirror stays within one 8-bit step of the reference except
    /// next to hard band edges, where it may take the neighbouring band.
    #[test]
    fn f32_mirror_matches_reference() {
        let params = [
            g(0, 0.0, 1.0),
            g(1, 0.5, 1.0),
            g(3, 0.66, 1.4),
            g(4, 1.0, 1.0),
            g(7, 0.0, 0.5),
            g(255, 0.5, 2.0),
        ];
        for p in &params {
            for k in 0..=20_000 {
                let i = -0.1 + 1.2 * k as f64 / 20_000.0;
                let r = omega_f64(i, p);
                let m = omega_f32(i as f32, p.q as f32, p.f as f32, p.p as f32) as f64;
                assert!(m.is_finite() && (0.0..=1.0).contains(&m));
                let near_edge = band_edge_distance(i, p) < 1e-4;
                if near_edge {
                    assert!((r - m).abs() <= 1.0 / p.q as f64 + 1e-6, "{p:?} i={i}");
                } else {
                    assert!((r - m).abs() <= 1.0 / 255.0, "{p:?} i={i}: {r} vs {m}");
                }
            }
        }
    }
}
