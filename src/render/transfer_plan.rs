//! Which texture-array layers, curve buffers and push-constant modes a
//! scene's feature sets need, for the chosen evaluation settings. Pure, so
//! that the choice can be tested without a GPU.

use crate::look::Resolved;
use crate::transfer::{gray_to_rgba, monotone_tangents, Interpolation, TransferFn};

use super::settings::{CurveEval, OmegaEval};

/// How one feature set's intensity is found on the GPU: the transfer
/// fields of its push constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShadeMode {
    /// The projected coordinate itself.
    None,
    /// A constant intensity.
    Gray(f32),
    /// A transfer function baked into a texture-array layer.
    Texture { layer: u32 },
    /// A curve evaluated in the shader from `count` control points,
    /// starting at `first`.
    Analytic { first: u32, count: u32 },
    /// The whole intensity, levels(ω(γ(p))), baked into a layer.
    BakedOmega { layer: u32 },
    /// γ(p) = p, ω and the levels in the shader, then the colour ramp in
    /// an RGBA layer maps the intensity to a colour.
    Ramp { layer: u32 },
    /// The colour ramp(levels(ω(p))) baked whole into an RGBA layer.
    BakedRamp { layer: u32 },
}

/// Texels of an RGBA transfer layer at the least.
pub const MIN_RAMP_TEXELS: u32 = 1024;

#[derive(Clone, Debug, Default, PartialEq)]
pub struct TransferPlan {
    /// Baked layers of the texture array, all `texels` wide, of
    /// `channels` values per texel.
    pub layers: Vec<Vec<f32>>,
    pub texels: u32,
    /// 4 (RGBA) where some object uses a colour ramp, else 1: gray scenes
    /// keep the one-channel array.
    pub channels: u32,
    /// Control points of analytic curves: (x, y, tangent, linear).
    pub curve_points: Vec<[f32; 4]>,
    pub per_feature: Vec<ShadeMode>,
    /// The layer of each resolved transfer function, where it has its own.
    pub transfer_layers: Vec<Option<u32>>,
}

impl TransferPlan {
    pub fn new(resolved: &Resolved, transfer_texels: u32, omega: OmegaEval, curves: CurveEval) -> Self {
        let color = resolved.transfers.iter().any(|t| t.ramp().is_some());
        let mut plan = Self {
            channels: if color { 4 } else { 1 },
            ..Self::default()
        };
        match omega {
            OmegaEval::Baked { texels } => {
                plan.texels = texels;
                plan.transfer_layers = vec![None; resolved.transfers.len()];
                // One layer per distinct (γ, ω, levels): the whole intensity.
                let mut keys: Vec<(usize, [u64; 5])> = Vec::new();
                for f in &resolved.features {
                    let g = &f.gradient;
                    let key = (
                        f.transfer,
                        [
                            f.bands().to_bits(),
                            g.f.to_bits(),
                            g.p.to_bits(),
                            f.levels[0].to_bits(),
                            f.levels[1].to_bits(),
                        ],
                    );
                    let layer = match keys.iter().position(|k| *k == key) {
                        Some(l) => l,
                        None => {
                            keys.push(key);
                            let n = texels.max(2);
                            let x = |k: u32| k as f64 / (n - 1) as f64;
                            let layer = match resolved.transfers[f.transfer].ramp() {
                                Some(r) => (0..n)
                                    .flat_map(|k| {
                                        let c = r.eval(f.intensity_of_coordinate(&resolved.transfers, x(k)));
                                        [c[0] as f32, c[1] as f32, c[2] as f32, 1.0]
                                    })
                                    .collect(),
                                None => {
                                    let gray: Vec<f32> = (0..n)
                                        .map(|k| f.intensity_of_coordinate(&resolved.transfers, x(k)) as f32)
                                        .collect();
                                    if color {
                                        gray_to_rgba(&gray)
                                    } else {
                                        gray
                                    }
                                }
                            };
                            plan.layers.push(layer);
                            keys.len() - 1
                        }
                    };
                    let layer = layer as u32;
                    plan.per_feature.push(match resolved.transfers[f.transfer].ramp() {
                        Some(_) => ShadeMode::BakedRamp { layer },
                        None => ShadeMode::BakedOmega { layer },
                    });
                }
            }
            OmegaEval::Shader => {
                // A ramp is sampled piecewise linearly between texels; at
                // 1024 the Oklab curve between two stops stays well within
                // 1/255 of the f64 ramp (128, the gray default, does not).
                let transfer_texels = if color {
                    transfer_texels.max(MIN_RAMP_TEXELS)
                } else {
                    transfer_texels
                };
                plan.texels = transfer_texels;
                let mut curve_ranges = vec![None; resolved.transfers.len()];
                for (k, t) in resolved.transfers.iter().enumerate() {
                    match (t, curves) {
                        (TransferFn::Curve { points, interpolation }, CurveEval::Analytic) => {
                            let first = plan.curve_points.len() as u32;
                            let tangents = monotone_tangents(points);
                            let linear = (*interpolation == Interpolation::Linear) as u32 as f32;
                            for (p, m) in points.iter().zip(&tangents) {
                                plan.curve_points.push([p[0] as f32, p[1] as f32, *m as f32, linear]);
                            }
                            curve_ranges[k] = Some((first, points.len() as u32));
                            plan.transfer_layers.push(None);
                        }
                        _ if t.needs_texture() => {
                            plan.transfer_layers.push(Some(plan.layers.len() as u32));
                            plan.layers.push(match color {
                                true => t.bake_rgba(transfer_texels),
                                false => t.bake(transfer_texels),
                            });
                        }
                        _ => plan.transfer_layers.push(None),
                    }
                }
                for f in &resolved.features {
                    let t = &resolved.transfers[f.transfer];
                    let m = match (t, plan.transfer_layers[f.transfer], curve_ranges[f.transfer]) {
                        (TransferFn::Gray(g), _, _) => ShadeMode::Gray(*g as f32),
                        (TransferFn::Colors(_), Some(layer), _) => ShadeMode::Ramp { layer },
                        (_, Some(layer), _) => ShadeMode::Texture { layer },
                        (_, _, Some((first, count))) => ShadeMode::Analytic { first, count },
                        _ => ShadeMode::None,
                    };
                    plan.per_feature.push(m);
                }
            }
        }
        plan
    }

    pub fn needs_texture(&self) -> bool {
        !self.layers.is_empty()
    }

    /// Whether some object's intensity becomes a colour through a ramp.
    pub fn uses_ramps(&self) -> bool {
        self.channels == 4
    }

    pub fn needs_curves(&self) -> bool {
        !self.curve_points.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color_ramp::{ColorRamp, RampSpace};
    use crate::look::FeatureSet;
    use crate::math::gradient::GradientParams;
    use crate::math::projector::Projector;

    fn resolved(transfers: Vec<TransferFn>) -> Resolved {
        let f = |t: usize| FeatureSet {
            projector: Projector::new(glam::DVec3::ZERO, glam::DVec3::X, 1.0, 1.0).unwrap(),
            gradient: GradientParams::new(3.0, 0.5, 1.0).unwrap(),
            levels: [0.1, 0.9],
            transfer: t,
            visible: true,
            shading: Default::default(),
            texture: None,
            band_length: None,
            contours: None,
        };
        Resolved {
            features: (0..transfers.len()).map(f).collect(),
            transfers,
        }
    }

    fn ramp() -> TransferFn {
        TransferFn::Colors(
            ColorRamp::new(vec![(0.0, [0.0, 0.2, 0.4]), (1.0, [1.0, 0.8, 0.6])], RampSpace::Srgb).unwrap(),
        )
    }

    #[test]
    fn gray_scenes_keep_one_channel_and_ramps_take_rgba_layers() {
        let curve = TransferFn::Curve {
            points: vec![[0.0, 0.2], [1.0, 0.9]],
            interpolation: Interpolation::Linear,
        };
        let gray = TransferPlan::new(&resolved(vec![curve.clone()]), 128, OmegaEval::Shader, CurveEval::Baked);
        assert_eq!((gray.channels, gray.texels, gray.layers[0].len()), (1, 128, 128));
        let both = TransferPlan::new(&resolved(vec![curve, ramp()]), 128, OmegaEval::Shader, CurveEval::Baked);
        assert!(both.uses_ramps());
        assert_eq!((both.channels, both.texels), (4, MIN_RAMP_TEXELS));
        assert!(both.layers.iter().all(|l| l.len() == 4 * MIN_RAMP_TEXELS as usize));
        assert_eq!(both.per_feature[0], ShadeMode::Texture { layer: 0 });
        assert_eq!(both.per_feature[1], ShadeMode::Ramp { layer: 1 });
        // The gray layer holds its value in r, g and b.
        assert_eq!(&both.layers[0][..4], &[0.2, 0.2, 0.2, 1.0]);
        let baked = TransferPlan::new(
            &resolved(vec![ramp()]),
            128,
            OmegaEval::Baked { texels: 64 },
            CurveEval::Baked,
        );
        assert_eq!(baked.per_feature[0], ShadeMode::BakedRamp { layer: 0 });
        let r = resolved(vec![ramp()]);
        let want = r.features[0].color_of_coordinate(&r.transfers, 1.0);
        let last = &baked.layers[0][63 * 4..];
        assert!(
            (0..3).all(|c| (last[c] as f64 - want[c]).abs() < 1e-6),
            "{last:?} vs {want:?}"
        );
    }
}
