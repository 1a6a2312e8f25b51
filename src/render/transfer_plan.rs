//! Which texture-array layers, curve buffers and push-constant modes a
//! scene's feature sets need, for the chosen evaluation settings. Pure, so
//! that the choice can be tested without a GPU.

use crate::look::Resolved;
use crate::transfer::{monotone_tangents, Interpolation, TransferFn};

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
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct TransferPlan {
    /// Baked layers of the texture array, all `texels` wide.
    pub layers: Vec<Vec<f32>>,
    pub texels: u32,
    /// Control points of analytic curves: (x, y, tangent, linear).
    pub curve_points: Vec<[f32; 4]>,
    pub per_feature: Vec<ShadeMode>,
    /// The layer of each resolved transfer function, where it has its own.
    pub transfer_layers: Vec<Option<u32>>,
}

impl TransferPlan {
    pub fn new(resolved: &Resolved, transfer_texels: u32, omega: OmegaEval, curves: CurveEval) -> Self {
        let mut plan = Self::default();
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
                            plan.layers.push(
                                (0..n)
                                    .map(|k| {
                                        f.intensity_of_coordinate(&resolved.transfers, k as f64 / (n - 1) as f64) as f32
                                    })
                                    .collect(),
                            );
                            keys.len() - 1
                        }
                    };
                    plan.per_feature.push(ShadeMode::BakedOmega { layer: layer as u32 });
                }
            }
            OmegaEval::Shader => {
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
                            plan.layers.push(t.bake(transfer_texels));
                        }
                        _ => plan.transfer_layers.push(None),
                    }
                }
                for f in &resolved.features {
                    let t = &resolved.transfers[f.transfer];
                    let m = match (t, plan.transfer_layers[f.transfer], curve_ranges[f.transfer]) {
                        (TransferFn::Gray(g), _, _) => ShadeMode::Gray(*g as f32),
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

    pub fn needs_curves(&self) -> bool {
        !self.curve_points.is_empty()
    }
}
