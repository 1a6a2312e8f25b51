//! The stability grid of the gradient function: extreme parameters, a
//! dense input grid with every band edge and its neighbouring floats, and
//! the checks every evaluation of ω must pass (finite, in [0, 1],
//! non-decreasing, within 1/255 of the f64 reference away from band edges,
//! within one band next to them). Shared by the tests and the benchmark.

use super::gradient::{
    band_edge_distance, band_edge_distance_real, omega_f64, omega_real_f64, Formula, GradientParams,
};

pub const GRID_Q: [u32; 7] = [0, 1, 2, 3, 7, 255, 65_535];
pub const GRID_F: [f64; 6] = [0.0, 1e-7, 0.5, 0.66, 1.0 - 1e-7, 1.0];
pub const GRID_P: [f64; 6] = [1e-6, 0.01, 1.0, 1.4, 10.0, 1000.0];

/// Inputs closer than this to a band edge, in band units (the distance of
/// `i^p · q` from the nearest integer), may land in the neighbouring band.
/// Where the fade is nearly 1 the ramp is this steep too, so the same zone
/// covers it. Chosen from the measured worst case (docs/accuracy.md).
pub const EDGE_ZONE: f64 = 1e-3;

/// An f32 output of k/255 differs from the f64 k/255 by up to this much; a
/// band flip at q = 255 is then 1/255 plus this.
pub const OUTPUT_ROUNDING: f64 = 1e-6;

/// Next to an edge an output may be one band off, plus this much float
/// rounding (absolute; for q = 65535 a band is only 1.5e-5 wide).
pub const NEAR_EDGE_SLACK: f64 = 2e-5;

/// Every (q, f, p) of the grid with the parameters rounded to f32, as the
/// GPU receives them: the comparison measures arithmetic, not the rounding
/// of `1 − 1e-7` to the nearest float.
pub fn grid_params() -> Vec<GradientParams> {
    let mut v = Vec::new();
    for &q in &GRID_Q {
        for &f in &GRID_F {
            for &p in &GRID_P {
                v.push(GradientParams {
                    q,
                    f: f as f32 as f64,
                    p: p as f32 as f64,
                    formula: Formula::Canonical,
                });
            }
        }
    }
    v
}

/// Sorted, deduplicated f32 inputs: a dense grid over [−0.1, 1.1] with 0
/// and 1, and every band edge (k/q)^(1/p) with its two neighbouring floats.
/// `edge_stride` > 1 keeps every n-th edge only (the GPU check uses it for
/// q = 65535, whose 65,536 edges times 36 parameter pairs are too many).
pub fn grid_inputs(g: &GradientParams, dense: usize, edge_stride: u32) -> Vec<f32> {
    let mut v: Vec<f32> = (0..=dense)
        .map(|k| (-0.1 + 1.2 * k as f64 / dense as f64) as f32)
        .collect();
    v.extend([0.0, 1.0, f32::MIN_POSITIVE, 1.0f32.next_down()]);
    if g.q > 0 {
        let stride = edge_stride.max(1);
        let mut k = 0;
        while k <= g.q {
            let e = ((k as f64 / g.q as f64).powf(1.0 / g.p)) as f32;
            v.extend([e.next_down(), e, e.next_up()]);
            k += if k + stride > g.q && k != g.q { g.q - k } else { stride };
        }
    }
    v.retain(|x| x.is_finite());
    v.sort_by(f32::total_cmp);
    v.dedup();
    v
}

/// What a set of evaluations of ω did against the reference.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GridReport {
    pub evaluated: usize,
    pub non_finite: usize,
    pub out_of_range: usize,
    /// Places where the output decreased as the input increased.
    pub decreasing: usize,
    /// Largest |output − reference| outside the edge zone.
    pub max_error: f64,
    pub near_edges: usize,
    /// Inputs in the edge zone whose output differs by more than 1/255.
    pub near_edges_off: usize,
    /// Largest error in the edge zone, in bands (1/q).
    pub max_near_edge_bands: f64,
    /// Largest amount by which an error in the edge zone exceeds one band.
    pub max_near_edge_excess: f64,
}

impl GridReport {
    pub fn add(&mut self, other: &GridReport) {
        self.evaluated += other.evaluated;
        self.non_finite += other.non_finite;
        self.out_of_range += other.out_of_range;
        self.decreasing += other.decreasing;
        self.max_error = self.max_error.max(other.max_error);
        self.near_edges += other.near_edges;
        self.near_edges_off += other.near_edges_off;
        self.max_near_edge_bands = self.max_near_edge_bands.max(other.max_near_edge_bands);
        self.max_near_edge_excess = self.max_near_edge_excess.max(other.max_near_edge_excess);
    }

    /// The acceptance rule of the stability grid.
    pub fn passes(&self) -> bool {
        self.non_finite == 0
            && self.out_of_range == 0
            && self.decreasing == 0
            && self.max_error <= 1.0 / 255.0 + OUTPUT_ROUNDING
            && self.max_near_edge_excess <= NEAR_EDGE_SLACK
    }
}

/// Checks outputs `out[k]` of ω at sorted `inputs[k]` for parameters `g`.
pub fn check(g: &GradientParams, inputs: &[f32], out: &[f32]) -> GridReport {
    check_against(
        g.q as f64,
        |i| omega_f64(i, g),
        |i| band_edge_distance(i, g),
        inputs,
        out,
    )
}

/// Real band counts of metric bands (`"band_length"`): fewer than one
/// band, whole counts, partial last bands, up to the largest count
/// accepted. With p = 1 a count is all that differs between band lengths
/// and object sizes; the f32 projection that produces ω's input is checked
/// by `metric::projection_grid`.
pub const METRIC_GRID_Q: [f64; 8] = [1e-9, 0.3, 1.0, 2.5, 10.5, 255.7, 4096.3, 65_534.9];

/// [`grid_inputs`] for a real band count (p = 1): the dense grid and every
/// band edge k/q with its neighbours (every `edge_stride`-th), and the end
/// of the partial last band, 1.
pub fn metric_grid_inputs(q: f64, dense: usize, edge_stride: u32) -> Vec<f32> {
    let mut v: Vec<f32> = (0..=dense)
        .map(|k| (-0.1 + 1.2 * k as f64 / dense as f64) as f32)
        .collect();
    v.extend([0.0, 1.0, f32::MIN_POSITIVE, 1.0f32.next_down()]);
    let last = q.floor() as u64;
    let mut k = 0u64;
    while k <= last {
        let e = (k as f64 / q) as f32;
        v.extend([e.next_down(), e, e.next_up()]);
        k += if k + edge_stride as u64 > last && k != last {
            last - k
        } else {
            edge_stride.max(1) as u64
        };
    }
    v.retain(|x| x.is_finite());
    v.sort_by(f32::total_cmp);
    v.dedup();
    v
}

/// Checks outputs of ω for a real band count `q`, fade `f` and p = 1
/// against [`omega_real_f64`].
pub fn check_metric(q: f64, f: f64, inputs: &[f32], out: &[f32]) -> GridReport {
    check_against(
        q,
        |i| omega_real_f64(i, q, f, 1.0),
        |i| band_edge_distance_real(i, q, 1.0),
        inputs,
        out,
    )
}

fn check_against(
    q: f64,
    reference: impl Fn(f64) -> f64,
    edge_distance: impl Fn(f64) -> f64,
    inputs: &[f32],
    out: &[f32],
) -> GridReport {
    let mut r = GridReport {
        evaluated: out.len(),
        ..Default::default()
    };
    // Fewer than one band: a band is still at most the whole range.
    let band = if q <= 0.0 { 1.0 } else { (1.0 / q).min(1.0) };
    let mut prev = f32::NEG_INFINITY;
    for (&i, &o) in inputs.iter().zip(out) {
        if !o.is_finite() {
            r.non_finite += 1;
            continue;
        }
        if !(0.0..=1.0).contains(&o) {
            r.out_of_range += 1;
        }
        if o < prev {
            r.decreasing += 1;
        }
        prev = o;
        let err = (o as f64 - reference(i as f64)).abs();
        if edge_distance(i as f64) < EDGE_ZONE {
            r.near_edges += 1;
            if err > 1.0 / 255.0 {
                r.near_edges_off += 1;
            }
            r.max_near_edge_bands = r.max_near_edge_bands.max(err / band);
            r.max_near_edge_excess = r.max_near_edge_excess.max(err - band);
        } else {
            r.max_error = r.max_error.max(err);
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inputs_include_edges_and_their_neighbours() {
        let g = GradientParams {
            q: 4,
            f: 1.0,
            p: 1.0,
            formula: Formula::Canonical,
        };
        let v = grid_inputs(&g, 100, 1);
        for e in [0.25f32, 0.5, 0.75, 1.0] {
            assert!(
                v.contains(&e) && v.contains(&e.next_up()) && v.contains(&e.next_down()),
                "{e}"
            );
        }
        assert!(v.windows(2).all(|w| w[0] < w[1]));
        let strided = grid_inputs(&GradientParams { q: 65_535, ..g }, 10, 1024);
        assert!(strided.contains(&1.0), "the last edge is always kept");
    }
}
