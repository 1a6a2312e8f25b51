//! Shading models per object: the paper's projected gradient and the
//! normal-based models it compares with (its Table 2, Figs. 8 and 9). γ and
//! ω apply to every model's intensity.

use glam::DVec3;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ShadingModel {
    /// The projected 1D gradient (the default).
    #[default]
    Gradient,
    /// Diffuse only, a headlight (the paper's Fig. 8).
    Phong,
    /// Cool-to-warm tones (Gooch et al. 1998) under a key light above and
    /// to the left of the eye.
    Gooch,
    /// Four steps of the headlight's N·L.
    Cel,
}

impl ShadingModel {
    pub const ALL: [ShadingModel; 4] = [Self::Gradient, Self::Phong, Self::Gooch, Self::Cel];

    pub fn name(self) -> &'static str {
        match self {
            Self::Gradient => "gradient",
            Self::Phong => "phong",
            Self::Gooch => "gooch",
            Self::Cel => "cel",
        }
    }

    pub fn parse(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| format!("unknown shading model {s:?}: expected gradient, phong, gooch or cel"))
    }

    /// The model's own intensity before γ and ω, given the unit normal
    /// facing the eye, the unit direction to the eye and the key light;
    /// `coordinate` is the gradient's projected p. The f64 twin of
    /// shaders/gbuffer.frag.
    pub fn base_intensity(self, coordinate: f64, normal: DVec3, to_eye: DVec3, key_light: DVec3) -> f64 {
        let ndl = normal.dot(to_eye).max(0.0);
        match self {
            Self::Gradient => coordinate,
            Self::Phong => ndl,
            Self::Cel => (ndl * 4.0).floor().min(3.0) / 3.0,
            Self::Gooch => 0.5 * (1.0 + normal.dot(key_light)),
        }
    }
}

/// The Gooch key light: up and to the left of the eye, in world space.
pub fn key_light(to_eye: DVec3, up: DVec3) -> DVec3 {
    let right = up.cross(to_eye).normalize_or(DVec3::X);
    let true_up = to_eye.cross(right);
    // Mostly from above-left, a little from the front: faces turned up and
    // left go warm, faces turned down and right cool.
    (to_eye * 0.3 + true_up * 0.8 - right * 0.6).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for m in ShadingModel::ALL {
            assert_eq!(ShadingModel::parse(m.name()), Ok(m));
        }
        assert!(ShadingModel::parse("toon").is_err());
    }

    #[test]
    fn cel_has_four_steps() {
        let e = DVec3::Z;
        let at = |c: f64| ShadingModel::Cel.base_intensity(0.0, DVec3::new((1.0 - c * c).sqrt(), 0.0, c), e, e);
        assert_eq!(at(0.1), 0.0);
        assert_eq!(at(0.3), 1.0 / 3.0);
        assert_eq!(at(0.6), 2.0 / 3.0);
        assert_eq!(at(1.0), 1.0);
    }

    #[test]
    fn key_light_is_above_and_left() {
        let l = key_light(DVec3::Z, DVec3::Y);
        assert!(l.y > 0.0 && l.x < 0.0 && l.z > 0.0);
        assert!((l.length() - 1.0).abs() < 1e-12);
    }
}
