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
                            g.q as u64,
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
