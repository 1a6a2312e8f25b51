//! Opening the window: RenderDoc (where asked for) before the instance,
//! the surface, device and presenter, the first session, and the panel's
//! start-up state.

use super::*;

/// A session for the window: live edits need one sample per pixel, ω in
/// the shader and baked curves, which `RenderSettings::new` gives.
pub(super) fn new_session(
    device: &Arc<Device>,
    validation: Option<Arc<ValidationLog>>,
    scene: Scene,
    style: Style,
    extent: [u32; 2],
    view: (Option<Orbit>, Option<ProjectionKind>),
    labels: bool,
) -> Result<Session> {
    let mut job = RenderJob {
        orbit: view.0,
        projection: view.1,
        ..RenderJob::new([extent[0].max(1), extent[1].max(1)])
    };
    job.settings.label_objects = labels;
    Session::with_device(device.clone(), validation, scene, style, &job)
}

impl Live {
    pub(super) fn start(event_loop: &ActiveEventLoop, args: &ViewArgs, style: Style, trace: bool) -> Result<Self> {
        let still_samples = args
            .samples
            .or(style.look.display.samples)
            .unwrap_or(crate::render::settings::DEFAULT_SAMPLES);
        let attrs = Window::default_attributes()
            .with_title("projtex")
            .with_inner_size(PhysicalSize::new(args.size[0], args.size[1]));
        let window = Arc::new(event_loop.create_window(attrs).context("opening the window")?);
        let display = window.display_handle().context("the window's display")?.as_raw();
        let handle = window.window_handle().context("the window's handle")?.as_raw();
        // An X window id is a C `unsigned long`: 32 bits on some targets.
        #[allow(clippy::unnecessary_cast)]
        let window_id = match handle {
            RawWindowHandle::Xlib(h) => h.window as u64,
            RawWindowHandle::Xcb(h) => h.window.get() as u64,
            _ => 0,
        };
        // RenderDoc hooks the instance, so it is loaded first.
        let capture = match &args.capture {
            Some(p) => Some(FrameCapture::new(p)?),
            None => FrameCapture::preloaded(),
        };
        let instance = Instance::with_surfaces(args.validate, display)?;
        let validation = args.validate.then(|| instance.log.clone());
        // SAFETY: the window outlives the surface: `Live` drops every user
        // of the surface, then the surface, before the window.
        let surface = unsafe { Surface::new(&instance, display, handle) }?;
        let device = Device::presenting(instance, args.device.as_deref(), &surface, crate::app::profiling(false))?;
        let labels = capture.is_some();
        // The surface is not named: it belongs to the loader's window-system
        // layer, and lavapipe crashes when asked to name it.
        log::info!("device: {} ({})", device.name, device.driver);
        let size = size_of(window.inner_size());
        let ppp = window.scale_factor() as f32;
        let presenter = Presenter::new(&device, &surface, size, args.present)?;
        log::info!("swapchain: {}", presenter.describe());
        let lay = layout(size, true, ppp);
        let extent = [lay.image[2], lay.image[3]];
        let mut message = None;
        let scene = match load_scene_segmented(args.scene.as_deref(), args.segment) {
            Ok(s) => s,
            Err(e) => {
                message = Some(format!("{e:#}; showing the built-in assembly"));
                default_scene()
            }
        };
        let session = match new_session(
            &device,
            validation.clone(),
            scene,
            style,
            extent,
            (args.orbit, args.projection),
            labels,
        ) {
            Ok(s) => s,
            Err(e) => {
                message = Some(format!("{e:#}; showing the built-in assembly"));
                new_session(
                    &device,
                    validation.clone(),
                    default_scene(),
                    Style::default(),
                    extent,
                    (args.orbit, args.projection),
                    labels,
                )?
            }
        };
        if let Some(m) = &message {
            eprintln!("error: {m}");
        }
        let egui = egui::Context::default();
        let max_texture = device.properties.limits.max_image_dimension2_d as usize;
        let egui_state = egui_winit::State::new(
            egui.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(ppp),
            None,
            Some(max_texture),
        );
        let save_path = args
            .style
            .clone()
            .unwrap_or_else(|| PathBuf::from("projtex-style.json"));
        let autosave = match crate::view::prompts::offer(&save_path) {
            Some(Ok(a)) => Some(a),
            Some(Err(e)) => {
                message.get_or_insert(format!("the autosave cannot be restored: {e}"));
                None
            }
            None => None,
        };
        let live = Self {
            egui_state,
            egui,
            presenter,
            saved: snapshot(&session),
            session,
            _surface: surface,
            device,
            validation,
            translator: Translator::new(DVec2::ZERO),
            panel: PanelState {
                // The figure beside its style, by default.
                export: figure::ExportForm {
                    path: save_path.with_extension("png").display().to_string(),
                    ..figure::ExportForm::default()
                },
                save_path: save_path.display().to_string(),
                message: message.map(|m| (m, true)),
                ..PanelState::default()
            },
            panel_shown: true,
            layout: lay,
            dirty: true,
            refused_extent: None,
            output_last: Access::Nothing,
            session_frames: 0,
            stats: FrameStats::default(),
            wake_at: None,
            still_samples,
            still_due: None,
            export: None,
            prompt: false,
            quit: false,
            autosave,
            focused: false,
            trace,
            capture: capture::WindowCapture::new(capture),
            segment: args.segment,
            window_id,
            window,
        };
        live.set_title();
        Ok(live)
    }
}
