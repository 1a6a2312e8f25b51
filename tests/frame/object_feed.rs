//! Objects fed by push constants and fed indirectly (records in a storage
//! buffer, one indirect multi-draw per shading model) render the same
//! image bit for bit; edits touch one record, visibility only the indirect
//! commands; push mode creates none of the indirect resources; `auto`
//! switches at its crossover.

use std::sync::Arc;

use projtex::bench::datasets::generate;
use projtex::framing::default_view;
use projtex::gpu::{Device, Instance};
use projtex::look::Resolved;
use projtex::render::settings::{ObjectFeed, Selection};
use projtex::render::{FrameRequest, RenderSettings, Renderer};
use projtex::scene::default_scene::default_scene;
use projtex::scene::Scene;
use projtex::shading::ShadingModel;
use projtex::style::Style;
use serde_json::json;

const EXTENT: [u32; 2] = [160, 120];

fn device() -> Arc<Device> {
    Device::new(Instance::new(true).unwrap(), None).unwrap()
}

/// Several shading models (several pipelines, so several indirect ranges),
/// every transfer mode, a hidden object and a selection.
fn style() -> Style {
    let v = json!({
        "defaults": {"gradient": {"q": 4, "f": 0.3}},
        "objects": [
            {"index": 0, "shading": "phong"},
            {"index": 1, "transfer": {"curve": [[0, 0.1], [0.4, 0.7], [1, 0.9]]}},
            {"index": 2, "transfer": {"gray": 0.5}},
            {"index": 3, "shading": "cel"},
            {"index": 4, "visible": false},
            {"index": 5, "shading": "phong", "gradient": {"q": 0}},
            {"index": 9, "shading": "gooch"}
        ]
    });
    Style::from_value(&v, "feed test style", std::path::Path::new(".")).unwrap()
}

fn renderer(device: &Arc<Device>, scene: &Scene, resolved: &Resolved, style: &Style, feed: ObjectFeed) -> Renderer {
    let settings = RenderSettings {
        objects: feed,
        selection: Selection {
            ids: vec![2, 7],
            reference: Some(7),
        },
        label_objects: true,
        ..RenderSettings::new(EXTENT)
    };
    Renderer::new(device, scene, resolved, &style.look, settings).unwrap()
}

fn image(r: &mut Renderer, scene: &Scene) -> image::RgbaImage {
    let bounds = scene.bounds();
    let camera = default_view(&bounds, EXTENT);
    let req = FrameRequest {
        output: true,
        ..FrameRequest::default()
    };
    r.render(scene, &camera, req).unwrap().image.unwrap()
}

fn assert_clean(device: &Device) {
    let log = &device.instance.log;
    assert_eq!((log.errors(), log.warnings()), (0, 0), "{}", log.messages().join("\n"));
}

#[test]
fn push_and_indirect_render_the_same_image() {
    let device = device();
    let scene = default_scene();
    let style = style();
    let resolved = style.resolve(&scene).unwrap();
    let mut push = renderer(&device, &scene, &resolved, &style, ObjectFeed::Push);
    let mut indirect = renderer(&device, &scene, &resolved, &style, ObjectFeed::Indirect);
    assert!(!push.indirect() && indirect.indirect());
    assert_eq!(image(&mut push, &scene), image(&mut indirect, &scene));
    assert_clean(&device);
}

#[test]
fn push_mode_creates_no_indirect_resources() {
    let device = device();
    let scene = default_scene();
    let style = style();
    let resolved = style.resolve(&scene).unwrap();
    let push = renderer(&device, &scene, &resolved, &style, ObjectFeed::Push);
    let stats = push.upload_stats();
    assert_eq!((stats.record_bytes, stats.command_bytes), (0, 0));
    assert!(!push.indirect());
}

#[test]
fn edits_rewrite_one_record_and_visibility_only_commands() {
    let device = device();
    let scene = default_scene();
    let style = style();
    let mut resolved = style.resolve(&scene).unwrap();
    let mut r = renderer(&device, &scene, &resolved, &style, ObjectFeed::Indirect);
    image(&mut r, &scene);
    let draws = |k: usize| scene.objects[k].draws.len() as u64 * 20;
    let all_draws: u64 = (0..scene.objects.len()).map(draws).sum();
    let start = r.upload_stats();
    assert_eq!(start.record_bytes, scene.objects.len() as u64 * 112);
    assert_eq!(start.command_bytes, all_draws);

    // A gradient edit: one record, no command.
    resolved.features[6].gradient.q = 9;
    r.update_features(&scene, &resolved, &[6]).unwrap();
    let s = r.upload_stats();
    assert_eq!(s.record_bytes - start.record_bytes, 112);
    assert_eq!(s.command_bytes, start.command_bytes);

    // Hiding: that object's commands, no record.
    resolved.features[8].visible = false;
    r.update_features(&scene, &resolved, &[8]).unwrap();
    let t = r.upload_stats();
    assert_eq!(t.record_bytes, s.record_bytes);
    assert_eq!(t.command_bytes - s.command_bytes, draws(8));

    // Another shading model reorders the groups: every command.
    resolved.features[10].shading = ShadingModel::Cel;
    r.update_features(&scene, &resolved, &[10]).unwrap();
    let u = r.upload_stats();
    assert_eq!(u.command_bytes - t.command_bytes, all_draws);

    // The edited frame is what a new renderer with the edits draws.
    let edited = image(&mut r, &scene);
    let mut fresh = renderer(&device, &scene, &resolved, &style, ObjectFeed::Push);
    assert_eq!(edited, image(&mut fresh, &scene));
    assert_clean(&device);
}

#[test]
fn auto_switches_at_the_crossover() {
    let device = device();
    let n = ObjectFeed::AUTO_CROSSOVER;
    for (objects, indirect) in [(n - 1, false), (n, true)] {
        let scene = generate("feed test", objects, 4 * objects, 2 * objects).unwrap();
        let style = Style::default();
        let resolved = style.resolve(&scene).unwrap();
        let settings = RenderSettings::new([64, 48]);
        assert_eq!(settings.objects, ObjectFeed::Auto);
        let r = Renderer::new(&device, &scene, &resolved, &style.look, settings).unwrap();
        assert_eq!(r.indirect(), indirect && device.indirect_draws(), "{objects} objects");
    }
}
