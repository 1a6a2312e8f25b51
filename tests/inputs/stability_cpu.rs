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

/// Metric bands: ω for real band counts (fewer than one band, partial
/// last bands, up to the largest count accepted), f32 mirror against the
/// f64 reference over the whole grid of fades.
#[test]
fn metric_grid_f32_mirror_passes() {
    use projtex::math::stability::{check_metric, metric_grid_inputs, GRID_F, METRIC_GRID_Q};
    let mut total = GridReport::default();
    let mut failures = Vec::new();
    for &q in &METRIC_GRID_Q {
        for &f in &GRID_F {
            let (q32, f32_) = (q as f32, f as f32);
            let inputs = metric_grid_inputs(q32 as f64, 20_000, 1);
            let out: Vec<f32> = inputs.iter().map(|&i| omega_f32(i, q32, f32_, 1.0)).collect();
            let r = check_metric(q32 as f64, f32_ as f64, &inputs, &out);
            if !r.passes() {
                failures.push(format!("q = {q}, f = {f}: {r:?}"));
            }
            total.add(&r);
        }
    }
    eprintln!("metric CPU grid: {total:?}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // ω is well defined at p = 1 with a partial last band: the end of the
    // last ramp, below 1 and never NaN.
    let end = omega_f32(1.0, 10.5, 0.0, 1.0);
    assert!((end - 10.5 / 10.5).abs() < 1e-6, "{end}");
    let end = omega_f32(1.0, 10.5, 1.0, 1.0);
    assert!((end - 10.0 / 10.5).abs() < 1e-6, "{end}");
}

/// The f32 projection of the band coordinate on objects spanning 1e-3 to
/// 1e5 units, near and far from the origin: within the bound that
/// `band_length` is checked against wherever it applies, and every
/// accepted case within a 64th of a band.
#[test]
fn metric_grid_projection_stays_within_its_bound() {
    use projtex::math::metric::{projection_grid, ERROR_CONSTANT, MAX_BAND_ERROR};
    let cases = projection_grid(4_096);
    let mut worst_ratio: f64 = 0.0;
    for c in &cases {
        // The measured constant C of the bound (ERROR_CONSTANT has margin).
        worst_ratio = worst_ratio.max(c.measured / c.bound * ERROR_CONSTANT);
        assert!(c.measured <= c.bound, "{c:?}");
        if c.accepted {
            assert!(c.measured <= MAX_BAND_ERROR, "{c:?}");
        }
        eprintln!(
            "span {:e}, offset {:e}, {} bands: error {:.2e} bands (bound {:.2e}){}",
            c.span,
            c.offset,
            c.bands,
            c.measured,
            c.bound,
            if c.accepted { "" } else { ", refused" }
        );
    }
    eprintln!("measured C = {worst_ratio:.2} (ERROR_CONSTANT = {ERROR_CONSTANT})");
    assert!(cases.iter().any(|c| !c.accepted), "the grid reaches the refused cases");
    assert!(cases.iter().filter(|c| c.accepted).count() > cases.len() / 3);
}
