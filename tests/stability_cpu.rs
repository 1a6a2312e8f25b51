//! The full stability grid of ω on the CPU: the f32 mirror of the GLSL
//! against the f64 reference, at every extreme parameter and every band edge.

use projtex::math::gradient::{listing_f32, omega_f32};
use projtex::math::stability::{check, grid_inputs, grid_params, GridReport, EDGE_ZONE};

#[test]
fn f32_mirror_passes_the_whole_grid() {
    let mut total = GridReport::default();
    let mut failures = Vec::new();
    for g in grid_params() {
        let inputs = grid_inputs(&g, 20_000, 1);
        let out: Vec<f32> = inputs
            .iter()
            .map(|&i| omega_f32(i, g.q as f32, g.f as f32, g.p as f32))
            .collect();
        let r = check(&g, &inputs, &out);
        if !r.passes() {
            failures.push(format!("{g:?}: {r:?}"));
        }
        total.add(&r);
    }
    eprintln!("CPU grid: {total:?} (edge zone {EDGE_ZONE} bands)");
    assert!(
        failures.is_empty(),
        "{} parameter sets fail:\n{}",
        failures.len(),
        failures.join("\n")
    );
    assert!(total.evaluated > 5_000_000, "the grid is dense: {}", total.evaluated);
}

/// Listing 1 as printed fails the grid in the ways docs/accuracy.md
/// describes: NaN at f = 1, values above 1, and jumps at band edges.
#[test]
fn paper_listing_fails_where_documented() {
    assert!(listing_f32(0.3, 4.0, 1.0, 1.0).is_nan(), "f = 1 divides 0 by 0");
    assert!((listing_f32(1.0, 7.0, 0.5, 1.0) - 1.125).abs() < 1e-6);
    assert!(listing_f32(1.0, 255.0, 0.5, 1.0) > 1.0);
    // With a fade the canonical function is continuous; the listing jumps
    // by 1/q − 1/(q+1) at each band edge (0.083 for q = 3).
    let below = listing_f32(1.0f32 / 3.0 - 1e-6, 3.0, 0.0, 1.0);
    let above = listing_f32(1.0f32 / 3.0 + 1e-6, 3.0, 0.0, 1.0);
    assert!(
        (above - below - (1.0 / 3.0 - 1.0 / 4.0)).abs() < 1e-3,
        "{below} {above}"
    );
    assert!((omega_f32(1.0 / 3.0 + 1e-6, 3.0, 0.0, 1.0) - omega_f32(1.0 / 3.0 - 1e-6, 3.0, 0.0, 1.0)).abs() < 1e-5);
}
