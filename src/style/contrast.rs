//! Contrast-aware initial levels (`"defaults": {"contrast": "auto"}`): the
//! paper's own limitation (its Section 6) is that the initial gradients need
//! fine-tuning by hand. Two things go wrong with its heuristics on real
//! assemblies: a gradient that ends at white vanishes into a white
//! background, and two parts that meet can show the same tone along their
//! common border, so the eye reads them as one.
//!
//! `auto` fixes both where the style leaves the levels open:
//! - the levels span a range that stops short of the background's tone
//!   ([`auto_range`]): on white, 0.1 to 0.85, so the lightest object tone
//!   is 38 code values below the background;
//! - each object gets one of six level choices within that range: the whole
//!   range or its light or dark part, each either way round (a reversed
//!   range runs the gradient the other way). They are chosen together so
//!   that parts that meet in 3D ([`crate::math::adjacency`]) differ in tone
//!   where they meet, by iterated conditional modes: each object in turn
//!   takes the choice that costs least given its neighbours', until no
//!   choice changes.
//!
//! The choice depends on the geometry, the defaults and the background
//! only, never on per-object overrides or a view: an override that sets an
//! object's levels wins for that object and moves no other object's
//! choice, so an edited style reloads as it was saved.

use glam::DVec3;

use super::{Style, StyleError};
use crate::look::ObjectStyle;
use crate::math::adjacency::{self, Contact, Reach, Triangles};
use crate::scene::Scene;
use crate::shading::ShadingModel;
use crate::transfer::TransferFn;

/// How initial levels are chosen where no setting gives them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Contrast {
    /// Per object, for contrast with the background and with neighbours.
    #[default]
    Auto,
    /// The paper's heuristics: [`PAPER_LEVELS`] for every object.
    Paper,
}

/// The levels the paper's heuristics give every object.
pub const PAPER_LEVELS: [f64; 2] = [0.3, 1.0];

/// How far the level range stays from the background's gray.
pub const BACKGROUND_GAP: f64 = 0.15;

/// The widest level range `auto` uses. Two parts that only overlap in a
/// view (no 3D contact can see that) show unrelated tones, and the wider
/// the range, the rarer equal ones are: 0.75 is 191 code values, where
/// two uniformly spread tones are within 8 of each other 8% of the time.
pub const RANGE_WIDTH: f64 = 0.75;

/// Surfaces closer than this fraction of the scene radius meet.
pub const REACH: f64 = 0.005;

/// Surface samples for finding contacts, at most about this many.
pub const SAMPLE_BUDGET: usize = 200_000;

/// Below this tone difference a border between two parts counts as weak
/// (the cost rises linearly to it); 0.12 is 31 code values, well above
/// what the eye needs, so that rounding and edges leave a margin.
pub const TONE_GAP: f64 = 0.12;

/// The part of the range a light or dark choice leaves out.
const PART: f64 = 0.4;

/// What each choice costs per unit of contact area before any contact is
/// counted: the whole range forward is the paper's look and costs nothing,
/// reversed ranges a little, partial ranges (flatter shading) more.
const PRIOR: [f64; 6] = [0.0, 0.01, 0.05, 0.06, 0.05, 0.06];

/// Sweeps of the choice over all objects, at most.
const SWEEPS: usize = 12;

/// The level range for a background: [`RANGE_WIDTH`] wide (less where
/// there is no room), on the side of the background's gray with more room,
/// [`BACKGROUND_GAP`] away from it. On white that is [0.1, 0.85]: the
/// lightest face stays 38 code values darker than the background, and the
/// darkest is 26 above black, where the edges of the enhancement pass
/// still show (they scale a tone by 0.15).
pub fn auto_range(background: [f64; 3]) -> [f64; 2] {
    // Rec. 709 weights on the code values: the gray the eye compares with.
    let y = 0.2126 * background[0] + 0.7152 * background[1] + 0.0722 * background[2];
    if y >= 0.5 {
        let hi = y - BACKGROUND_GAP;
        [(hi - RANGE_WIDTH).max(0.0), hi]
    } else {
        let lo = y + BACKGROUND_GAP;
        [lo, (lo + RANGE_WIDTH).min(1.0)]
    }
}

/// The six level choices within `range`, in order of preference.
pub fn choices(range: [f64; 2]) -> [[f64; 2]; 6] {
    let [lo, hi] = range;
    let cut = PART * (hi - lo);
    [
        [lo, hi],
        [hi, lo],
        [lo + cut, hi],
        [hi, lo + cut],
        [lo, hi - cut],
        [hi - cut, lo],
    ]
}

/// The triangles of an object, in world coordinates.
pub fn object_triangles(scene: &Scene, k: usize) -> Triangles {
    let o = &scene.objects[k];
    o.draws
        .iter()
        .flat_map(|d| scene.indices[d.first_index as usize..(d.first_index + d.index_count) as usize].chunks_exact(3))
        .map(|t| [t[0], t[1], t[2]].map(|i| scene.world_position(i)))
        .collect()
}

/// Where the scene's parts meet, as [`auto_levels`] sees it.
pub fn scene_contacts(scene: &Scene) -> Vec<Contact> {
    let aabbs: Vec<_> = scene.objects.iter().map(|o| o.aabb).collect();
    adjacency::contacts(
        &aabbs,
        |k| object_triangles(scene, k),
        Reach {
            distance: REACH * scene.radius(),
            budget: SAMPLE_BUDGET,
        },
    )
}

/// The levels `auto` gives each object of the scene.
pub fn auto_levels(style: &Style, scene: &Scene) -> Result<Vec<[f64; 2]>, StyleError> {
    let options = choices(auto_range(style.look.display.background));
    let n = scene.objects.len();
    // Only the projected gradient's tone is known without a view.
    if n < 2 || style.defaults.shading.unwrap_or_default() != ShadingModel::Gradient {
        return Ok(vec![options[0]; n]);
    }
    // ω(γ(p)) of every object under the defaults: the tone at levels [0, 1].
    let transfers = [style.defaults.transfer.clone().unwrap_or(TransferFn::None)];
    let unit = ObjectStyle {
        levels: Some([0.0, 1.0]),
        ..style.defaults.clone()
    };
    let features = scene
        .objects
        .iter()
        .map(|o| style.feature_set(scene, o, &unit, 0))
        .collect::<Result<Vec<_>, _>>()?;
    let tone = |k: u32, p: DVec3| features[k as usize].intensity(&transfers, p);
    let contacts: Vec<Border> = scene_contacts(scene)
        .iter()
        .map(|c| Border {
            a: c.a,
            b: c.b,
            wa: tone(c.a, c.at_a),
            wb: tone(c.b, c.at_b),
            area: c.area,
        })
        .collect();
    Ok(choose(n, &contacts, &options).into_iter().map(|c| options[c]).collect())
}

/// One contact with the tones of both sides at levels [0, 1].
#[derive(Clone, Copy, Debug)]
pub struct Border {
    pub a: u32,
    pub b: u32,
    pub wa: f64,
    pub wb: f64,
    pub area: f64,
}

fn level(l: [f64; 2], w: f64) -> f64 {
    l[0] + (l[1] - l[0]) * w
}

/// What a contact costs: nothing at a tone difference of [`TONE_GAP`] or
/// more, its whole area at none.
fn weakness(d: f64) -> f64 {
    (1.0 - d.abs() / TONE_GAP).max(0.0)
}

/// The choice for each of `n` objects (indices into `options`) that makes
/// the borders strongest, by iterated conditional modes from the first
/// choice everywhere. Objects go in order of contact area (largest first,
/// then index), so the result depends on nothing but the input.
pub fn choose(n: usize, borders: &[Border], options: &[[f64; 2]; 6]) -> Vec<usize> {
    let mut by_object: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut area = vec![0.0f64; n];
    for (i, b) in borders.iter().enumerate() {
        for k in [b.a, b.b] {
            by_object[k as usize].push(i as u32);
            area[k as usize] += b.area;
        }
    }
    let mut order: Vec<usize> = (0..n).filter(|&k| area[k] > 0.0).collect();
    order.sort_by(|&x, &y| area[y].total_cmp(&area[x]).then(x.cmp(&y)));
    let mut pick = vec![0usize; n];
    for _ in 0..SWEEPS {
        let mut changed = false;
        for &k in &order {
            let cost = |c: usize| {
                let own = options[c];
                let mut total = PRIOR[c] * area[k];
                for &i in &by_object[k] {
                    let b = &borders[i as usize];
                    let (mine, theirs, other) = if b.a as usize == k {
                        (b.wa, b.wb, b.b)
                    } else {
                        (b.wb, b.wa, b.a)
                    };
                    let d = level(own, mine) - level(options[pick[other as usize]], theirs);
                    total += b.area * weakness(d);
                }
                total
            };
            let mut best = (cost(pick[k]), pick[k]);
            for c in 0..options.len() {
                let v = cost(c);
                // Strictly better only, so that the sweep ends.
                if v < best.0 - 1e-12 * area[k] {
                    best = (v, c);
                }
            }
            if best.1 != pick[k] {
                pick[k] = best.1;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    pick
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_range_keeps_away_from_the_background() {
        let white = auto_range([1.0; 3]);
        assert!(
            (white[0] - 0.1).abs() < 1e-12 && (white[1] - 0.85).abs() < 1e-12,
            "{white:?}"
        );
        let black = auto_range([0.0; 3]);
        assert!(
            (black[0] - 0.15).abs() < 1e-12 && (black[1] - 0.9).abs() < 1e-12,
            "{black:?}"
        );
        for g in [0.3, 0.5, 0.7] {
            let [lo, hi] = auto_range([g; 3]);
            assert!(lo >= 0.0 && hi <= 1.0 && lo < hi);
            assert!(
                g <= lo - BACKGROUND_GAP + 1e-12 || g >= hi + BACKGROUND_GAP - 1e-12,
                "{g}: {lo} {hi}"
            );
        }
    }

    fn style(v: serde_json::Value) -> Style {
        Style::from_value(&v, "s.json", std::path::Path::new(".")).unwrap()
    }

    /// The weak border area between parts that meet, under given levels.
    fn weak_area(scene: &Scene, levels: &[[f64; 2]]) -> f64 {
        let st = Style::default();
        let unit = ObjectStyle {
            levels: Some([0.0, 1.0]),
            ..st.defaults.clone()
        };
        let t = [TransferFn::None];
        let f: Vec<_> = scene
            .objects
            .iter()
            .map(|o| st.feature_set(scene, o, &unit, 0).unwrap())
            .collect();
        scene_contacts(scene)
            .iter()
            .map(|c| {
                let ta = level(levels[c.a as usize], f[c.a as usize].intensity(&t, c.at_a));
                let tb = level(levels[c.b as usize], f[c.b as usize].intensity(&t, c.at_b));
                c.area * weakness(ta - tb)
            })
            .sum()
    }

    #[test]
    fn the_built_in_assembly_gets_stronger_borders_and_explicit_levels_win() {
        let scene = crate::scene::default_scene::default_scene();
        let auto = Style::default().per_object(&scene).unwrap();
        let paper = style(serde_json::json!({"defaults": {"contrast": "paper"}}))
            .per_object(&scene)
            .unwrap();
        assert!(paper.iter().all(|s| s.levels == Some(PAPER_LEVELS)));
        let levels = |p: &[ObjectStyle]| p.iter().map(|s| s.levels.unwrap()).collect::<Vec<_>>();
        let (a, p) = (weak_area(&scene, &levels(&auto)), weak_area(&scene, &levels(&paper)));
        assert!(a < 0.5 * p, "weak border area: auto {a}, paper {p}");
        // The same on every run.
        assert_eq!(auto, Style::default().per_object(&scene).unwrap());
        // An override wins for its object and moves no other.
        let one = style(serde_json::json!({"objects": [{"index": 3, "gradient": {"levels": [0.2, 0.4]}}]}))
            .per_object(&scene)
            .unwrap();
        for (k, (x, y)) in one.iter().zip(&auto).enumerate() {
            if k == 3 {
                assert_eq!(x.levels, Some([0.2, 0.4]));
            } else {
                assert_eq!(x, y, "object {k}");
            }
        }
        // Levels in the defaults leave nothing to choose.
        let all = style(serde_json::json!({"defaults": {"gradient": {"levels": [0.2, 0.9]}}}))
            .per_object(&scene)
            .unwrap();
        assert!(all.iter().all(|s| s.levels == Some([0.2, 0.9])));
        // Every choice stays within the range and away from the background.
        let [lo, hi] = auto_range([1.0; 3]);
        for s in &auto {
            let [x, y] = s.levels.unwrap();
            assert!((lo..=hi).contains(&x) && (lo..=hi).contains(&y), "{x} {y}");
        }
    }

    #[test]
    fn contrast_is_read_from_the_defaults_only() {
        let e = Style::from_value(
            &serde_json::json!({"defaults": {"contrast": "best"}}),
            "s.json",
            std::path::Path::new("."),
        )
        .unwrap_err();
        assert_eq!(e.path, "defaults.contrast");
        assert!(e.message.contains("auto or paper"), "{}", e.message);
        let e = Style::from_value(
            &serde_json::json!({"objects": [{"index": 0, "contrast": "paper"}]}),
            "s.json",
            std::path::Path::new("."),
        )
        .unwrap_err();
        assert_eq!(e.path, "objects[0].contrast");
        assert_eq!(Style::default().contrast, Contrast::Auto);
        assert_eq!(
            style(serde_json::json!({"defaults": {"contrast": "paper"}})).contrast,
            Contrast::Paper
        );
    }

    #[test]
    fn parts_that_meet_get_different_tones() {
        // Two gradients side by side that meet along their whole length with
        // equal tones: one of them turns round or moves to another part of
        // the range, and a third part that meets neither keeps the first
        // choice.
        let options = choices([0.25, 0.85]);
        let borders: Vec<Border> = (0..11)
            .map(|i| {
                let w = i as f64 / 10.0;
                Border {
                    a: 0,
                    b: 1,
                    wa: w,
                    wb: w,
                    area: 1.0,
                }
            })
            .collect();
        let pick = choose(3, &borders, &options);
        assert_eq!(pick[2], 0);
        let weak: f64 = borders
            .iter()
            .map(|b| weakness(level(options[pick[0]], b.wa) - level(options[pick[1]], b.wb)))
            .sum();
        assert!(weak < 3.0, "{pick:?}: {weak}");
        assert_eq!(pick, choose(3, &borders, &options));
        // Gradients meeting end to end, light end to dark end, stay as they are.
        let ends = [Border {
            a: 0,
            b: 1,
            wa: 1.0,
            wb: 0.0,
            area: 1.0,
        }];
        assert_eq!(choose(2, &ends, &options), vec![0, 0]);
    }
}
