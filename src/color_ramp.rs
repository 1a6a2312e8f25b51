//! Colour ramps: a transfer function that maps the final intensity
//! levels(ω(p)) to a colour, after ω (as the gray ramp, the intensity
//! itself, does). The reference here is f64; the GPU samples the ramp baked
//! into an RGBA layer of the transfer array.
//!
//! Colours are sRGB-encoded codes in [0, 1] (the output image's values, as
//! every intensity in projtex is). `srgb` interpolates those encoded values
//! directly; `oklab` decodes them with the piecewise sRGB transfer function
//! (IEC 61966-2-1) to linear light, converts to Oklab (Ottosson 2020),
//! interpolates there, converts back and encodes again. A mix of two sRGB
//! colours in Oklab can leave the sRGB gamut by a little; linear light is
//! clamped to [0, 1] before encoding.

use std::ops::RangeInclusive;

/// Where a ramp interpolates between its stops.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RampSpace {
    /// The perceptual Oklab space: even steps in lightness and hue.
    #[default]
    Oklab,
    /// The sRGB-encoded values themselves.
    Srgb,
}

/// Stops a ramp may have: two hold both ends; the bound keeps a file's
/// ramp to what a person writes.
pub const STOPS: RangeInclusive<usize> = 2..=256;

#[derive(Clone, Debug, PartialEq)]
pub struct ColorRamp {
    /// Positions strictly increasing in [0, 1], each with an sRGB-encoded
    /// colour; below the first and above the last the end colours hold.
    pub stops: Vec<(f64, [f64; 3])>,
    pub space: RampSpace,
}

impl ColorRamp {
    /// Checks the stops (count, positions in [0, 1], strictly increasing,
    /// colours in [0, 1]).
    pub fn new(stops: Vec<(f64, [f64; 3])>, space: RampSpace) -> Result<Self, String> {
        check_stops(&stops)?;
        Ok(Self { stops, space })
    }

    /// The f64 reference colour at `x` (clamped to [0, 1]; NaN reads 0).
    pub fn eval(&self, x: f64) -> [f64; 3] {
        let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
        let s = &self.stops;
        if x <= s[0].0 {
            return s[0].1;
        }
        let last = s[s.len() - 1];
        if x >= last.0 {
            return last.1;
        }
        let k = s.windows(2).position(|w| x < w[1].0).unwrap_or(s.len() - 2);
        let ((x0, c0), (x1, c1)) = (s[k], s[k + 1]);
        let t = (x - x0) / (x1 - x0);
        match self.space {
            RampSpace::Srgb => lerp3(c0, c1, t),
            RampSpace::Oklab => {
                let (a, b) = (srgb_to_oklab(c0), srgb_to_oklab(c1));
                oklab_to_srgb(lerp3(a, b, t))
            }
        }
    }

    /// `n` RGBA texels, texel k holding the colour at k / (n − 1), as
    /// [`crate::transfer::TransferFn::bake`] places gray values.
    pub fn bake_rgba(&self, n: u32) -> Vec<f32> {
        let n = n.max(2);
        (0..n)
            .flat_map(|k| {
                let [r, g, b] = self.eval(k as f64 / (n - 1) as f64);
                [r as f32, g as f32, b as f32, 1.0]
            })
            .collect()
    }
}

/// The checks of [`ColorRamp::new`], worded for a file's reader.
pub fn check_stops(stops: &[(f64, [f64; 3])]) -> Result<(), String> {
    if !STOPS.contains(&stops.len()) {
        return Err(format!(
            "a colour ramp needs {} to {} stops, got {}",
            STOPS.start(),
            STOPS.end(),
            stops.len()
        ));
    }
    for (k, (x, c)) in stops.iter().enumerate() {
        if !(0.0..=1.0).contains(x) {
            return Err(format!("stop {k}: position {x} is outside [0, 1]"));
        }
        if k > 0 && *x <= stops[k - 1].0 {
            return Err(format!("stop {k}: position {x} does not increase"));
        }
        if !c.iter().all(|v| (0.0..=1.0).contains(v)) {
            return Err(format!("stop {k}: colour {c:?} is outside [0, 1]"));
        }
    }
    Ok(())
}

/// `#rrggbb` (or `#rgb`) to sRGB-encoded values in [0, 1].
pub fn parse_hex(s: &str) -> Result<[f64; 3], String> {
    let bad = || format!("{s:?} is not a colour: expected \"#rrggbb\" or \"#rgb\"");
    let digits = s.strip_prefix('#').ok_or_else(bad)?;
    if !digits.chars().all(|c| c.is_ascii_hexdigit()) {
        return Err(bad());
    }
    let v: Vec<u8> = match digits.len() {
        6 => (0..3)
            .map(|k| u8::from_str_radix(&digits[2 * k..2 * k + 2], 16))
            .collect::<Result<_, _>>()
            .map_err(|_| bad())?,
        3 => (0..3)
            .map(|k| u8::from_str_radix(&digits[k..k + 1], 16).map(|d| d * 17))
            .collect::<Result<_, _>>()
            .map_err(|_| bad())?,
        _ => return Err(bad()),
    };
    Ok([v[0], v[1], v[2]].map(|b| b as f64 / 255.0))
}

/// `#rrggbb` of a colour (each channel rounded to 8 bits: a colour read
/// from a file writes back as it was).
pub fn to_hex(c: [f64; 3]) -> String {
    let b = c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
    format!("#{:02x}{:02x}{:02x}", b[0], b[1], b[2])
}

fn lerp3(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    [0, 1, 2].map(|k| a[k] + (b[k] - a[k]) * t)
}

/// The sRGB EOTF: encoded value to linear light.
pub fn srgb_decode(v: f64) -> f64 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// Its inverse: linear light (clamped to [0, 1]) to the encoded value.
pub fn srgb_encode(l: f64) -> f64 {
    let l = if l.is_nan() { 0.0 } else { l.clamp(0.0, 1.0) };
    if l <= 0.0031308 {
        12.92 * l
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

/// Ottosson's matrices (linear sRGB → LMS → Oklab and back).
pub fn srgb_to_oklab(c: [f64; 3]) -> [f64; 3] {
    let [r, g, b] = c.map(srgb_decode);
    let l = 0.4122214708 * r + 0.5363325363 * g + 0.0514459929 * b;
    let m = 0.2119034982 * r + 0.6806995451 * g + 0.1073969566 * b;
    let s = 0.0883024619 * r + 0.2817188376 * g + 0.6299787005 * b;
    let [l, m, s] = [l, m, s].map(f64::cbrt);
    [
        0.2104542553 * l + 0.7936177850 * m - 0.0040720468 * s,
        1.9779984951 * l - 2.4285922050 * m + 0.4505937099 * s,
        0.0259040371 * l + 0.7827717662 * m - 0.8086757660 * s,
    ]
}

pub fn oklab_to_srgb(lab: [f64; 3]) -> [f64; 3] {
    let [ll, a, b] = lab;
    let l = ll + 0.3963377774 * a + 0.2158037573 * b;
    let m = ll - 0.1055613458 * a - 0.0638541728 * b;
    let s = ll - 0.0894841775 * a - 1.2914855480 * b;
    let [l, m, s] = [l, m, s].map(|x| x * x * x);
    [
        4.0767416621 * l - 3.3077115913 * m + 0.2309699292 * s,
        -1.2684380046 * l + 2.6097574011 * m - 0.3413193965 * s,
        -0.0041960863 * l - 0.7034186147 * m + 1.7076147010 * s,
    ]
    .map(srgb_encode)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(space: RampSpace) -> ColorRamp {
        let stops = ["#1d3557", "#a8dadc", "#f1faee"]
            .iter()
            .zip([0.0, 0.5, 1.0])
            .map(|(h, x)| (x, parse_hex(h).unwrap()))
            .collect();
        ColorRamp::new(stops, space).unwrap()
    }

    #[test]
    fn hex_reads_and_writes_back() {
        assert_eq!(parse_hex("#ff0080").unwrap(), [1.0, 0.0, 128.0 / 255.0]);
        assert_eq!(parse_hex("#f08").unwrap(), [1.0, 0.0, 136.0 / 255.0]);
        for bad in ["ff0080", "#ff008", "#gg0080", "#ff00800", "", "#+f0080"] {
            assert!(parse_hex(bad).is_err(), "{bad}");
        }
        for h in ["#1d3557", "#000000", "#ffffff", "#a8dadc"] {
            assert_eq!(to_hex(parse_hex(h).unwrap()), h);
        }
    }

    #[test]
    fn stops_are_checked() {
        let c = [0.5; 3];
        assert!(check_stops(&[(0.0, c)]).is_err());
        assert!(check_stops(&[(0.0, c), (0.0, c)])
            .unwrap_err()
            .contains("does not increase"));
        assert!(check_stops(&[(0.0, c), (1.5, c)])
            .unwrap_err()
            .contains("outside [0, 1]"));
        assert!(check_stops(&[(0.0, c), (1.0, [0.0, 2.0, 0.0])]).is_err());
        assert!(check_stops(&[(0.2, c), (0.7, c)]).is_ok());
    }

    #[test]
    fn both_spaces_hit_the_stops_and_hold_the_ends() {
        for space in [RampSpace::Oklab, RampSpace::Srgb] {
            let r = ramp(space);
            for (x, c) in &r.stops {
                let v = r.eval(*x);
                assert!(
                    (0..3).all(|k| (v[k] - c[k]).abs() < 1e-6),
                    "{space:?} {x}: {v:?} vs {c:?}"
                );
            }
            assert_eq!(r.eval(-1.0), r.stops[0].1);
            assert_eq!(r.eval(f64::NAN), r.stops[0].1);
            assert_eq!(r.eval(2.0), r.stops[2].1);
        }
    }

    #[test]
    fn srgb_interpolates_encoded_values_and_oklab_differs() {
        let black_white = |space| ColorRamp::new(vec![(0.0, [0.0; 3]), (1.0, [1.0; 3])], space).unwrap();
        assert_eq!(black_white(RampSpace::Srgb).eval(0.5), [0.5; 3]);
        // Oklab's midpoint, L = 0.5, is linear light 0.125: code 0.39.
        let mid = black_white(RampSpace::Oklab).eval(0.5)[0];
        assert!((mid - 0.5).abs() > 0.05, "{mid}");
        assert!((0.3..0.5).contains(&mid), "{mid}");
    }

    #[test]
    fn oklab_round_trips() {
        for c in [[0.1, 0.5, 0.9], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]] {
            let back = oklab_to_srgb(srgb_to_oklab(c));
            assert!((0..3).all(|k| (back[k] - c[k]).abs() < 1e-6), "{c:?} -> {back:?}");
        }
    }

    #[test]
    fn baking_places_stops_at_texel_centres() {
        let r = ramp(RampSpace::Oklab);
        let b = r.bake_rgba(129);
        assert_eq!(b.len(), 129 * 4);
        let mid = &b[64 * 4..64 * 4 + 4];
        let want = r.stops[1].1;
        assert!((0..3).all(|k| (mid[k] as f64 - want[k]).abs() < 1e-6));
        assert_eq!(mid[3], 1.0);
    }
}
