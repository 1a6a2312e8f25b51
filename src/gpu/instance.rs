//! Loading the Vulkan library at run time, the instance, and the debug
//! messenger that counts validation errors and warnings.

use std::ffi::{c_void, CStr};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex};

use ash::vk;

use super::{GpuError, VkResultExt};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Validation messages seen so far. Errors and warnings are counted; the
/// text of each is kept so a failing test can print it.
#[derive(Debug, Default)]
pub struct ValidationLog {
    errors: AtomicU32,
    warnings: AtomicU32,
    messages: Mutex<Vec<String>>,
}

impl ValidationLog {
    pub fn errors(&self) -> u32 {
        self.errors.load(Ordering::SeqCst)
    }

    pub fn warnings(&self) -> u32 {
        self.warnings.load(Ordering::SeqCst)
    }

    pub fn messages(&self) -> Vec<String> {
        self.messages.lock().map(|m| m.clone()).unwrap_or_default()
    }

    fn record(&self, severity: vk::DebugUtilsMessageSeverityFlagsEXT, text: String) {
        if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
            self.errors.fetch_add(1, Ordering::SeqCst);
            log::error!("{text}");
        } else if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING) {
            self.warnings.fetch_add(1, Ordering::SeqCst);
            log::warn!("{text}");
        } else {
            log::debug!("{text}");
            return;
        }
        if let Ok(mut m) = self.messages.lock() {
            m.push(text);
        }
    }
}

unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: `user` is the `ValidationLog` that the owning `Instance` keeps
    // alive until after the messenger is destroyed; `data` and its message
    // are valid for the duration of the callback per the spec.
    let (log, text) = unsafe {
        let log = &*(user as *const ValidationLog);
        let msg = if data.is_null() || (*data).p_message.is_null() {
            "(no message)".into()
        } else {
            CStr::from_ptr((*data).p_message).to_string_lossy().into_owned()
        };
        (log, msg)
    };
    log.record(severity, text);
    vk::FALSE
}

struct Messenger {
    loader: ash::ext::debug_utils::Instance,
    raw: vk::DebugUtilsMessengerEXT,
}

pub struct Instance {
    pub entry: ash::Entry,
    pub raw: ash::Instance,
    messenger: Option<Messenger>,
    pub log: Arc<ValidationLog>,
    /// Whether VK_EXT_debug_utils is enabled (object names and labels).
    pub debug_utils: bool,
    pub validation: bool,
    /// Whether the window system's surface extensions are enabled.
    pub surfaces: bool,
}

impl Instance {
    /// Loads the Vulkan library and creates an instance. With `validate`,
    /// the Khronos validation layer runs with synchronization validation
    /// and every error or warning is counted in [`Instance::log`].
    pub fn new(validate: bool) -> Result<Arc<Self>, GpuError> {
        Self::create(validate, &[])
    }

    /// An instance that can also make surfaces for windows of `display`:
    /// the window system's surface extensions are enabled here and only
    /// here, so that headless commands run where there is no display.
    pub fn with_surfaces(validate: bool, display: raw_window_handle::RawDisplayHandle) -> Result<Arc<Self>, GpuError> {
        let needed = ash_window::enumerate_required_extensions(display).map_err(|_| GpuError::MissingFeature {
            on: "Vulkan".into(),
            feature: format!("presenting to this window system ({display:?})"),
        })?;
        // SAFETY: each pointer is a static, NUL-terminated extension name.
        let needed: Vec<&CStr> = needed.iter().map(|&p| unsafe { CStr::from_ptr(p) }).collect();
        Self::create(validate, &needed)
    }

    fn create(validate: bool, required: &[&CStr]) -> Result<Arc<Self>, GpuError> {
        // SAFETY: loading the system Vulkan loader runs its initialisers;
        // that is what every Vulkan program must do.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| GpuError::NoDriver(e.to_string()))?;
        // SAFETY: plain queries on a loaded entry.
        let layers =
            unsafe { entry.enumerate_instance_layer_properties() }.call("vkEnumerateInstanceLayerProperties")?;
        let has_layer = layers.iter().any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER));
        if validate && !has_layer {
            return Err(GpuError::NoValidationLayer);
        }
        // SAFETY: as above.
        let exts = unsafe { entry.enumerate_instance_extension_properties(None) }
            .call("vkEnumerateInstanceExtensionProperties")?;
        let debug_utils = exts
            .iter()
            .any(|e| e.extension_name_as_c_str() == Ok(ash::ext::debug_utils::NAME));
        let mut ext_names = Vec::new();
        for &r in required {
            if !exts.iter().any(|e| e.extension_name_as_c_str() == Ok(r)) {
                return Err(GpuError::MissingFeature {
                    on: "the Vulkan driver".into(),
                    feature: format!(
                        "the instance extension {}, needed to present to a window",
                        r.to_string_lossy()
                    ),
                });
            }
            ext_names.push(r.as_ptr());
        }
        let surfaces = !required.is_empty();
        if debug_utils {
            ext_names.push(ash::ext::debug_utils::NAME.as_ptr());
        }
        let mut layer_names = Vec::new();
        if validate {
            layer_names.push(VALIDATION_LAYER.as_ptr());
            // SAFETY: as above, for the layer's own extensions.
            let layer_exts = unsafe { entry.enumerate_instance_extension_properties(Some(VALIDATION_LAYER)) }
                .call("vkEnumerateInstanceExtensionProperties")?;
            if layer_exts
                .iter()
                .any(|e| e.extension_name_as_c_str() == Ok(ash::ext::validation_features::NAME))
            {
                ext_names.push(ash::ext::validation_features::NAME.as_ptr());
            }
        }
        let has_features = ext_names.contains(&ash::ext::validation_features::NAME.as_ptr());
        let app = vk::ApplicationInfo::default()
            .application_name(c"projtex")
            .application_version(vk::make_api_version(0, 0, 1, 0))
            .engine_name(c"projtex")
            .api_version(vk::API_VERSION_1_2);
        let log = Arc::new(ValidationLog::default());
        let severity = vk::DebugUtilsMessageSeverityFlagsEXT::ERROR
            | vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
            | vk::DebugUtilsMessageSeverityFlagsEXT::INFO;
        let mut messenger_info = vk::DebugUtilsMessengerCreateInfoEXT::default()
            .message_severity(severity)
            .message_type(
                vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                    | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                    | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
            )
            .pfn_user_callback(Some(debug_callback))
            .user_data(Arc::as_ptr(&log) as *mut c_void);
        let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
        let mut info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layer_names)
            .enabled_extension_names(&ext_names);
        if validate && debug_utils {
            // Chained here too, so instance creation and destruction are covered.
            info = info.push_next(&mut messenger_info);
        }
        if validate && has_features {
            info = info.push_next(&mut features);
        }
        // SAFETY: every pointer in `info` refers to locals alive for the call.
        let raw = unsafe { entry.create_instance(&info, None) }.map_err(|e| match e {
            vk::Result::ERROR_INCOMPATIBLE_DRIVER => GpuError::NoDriver("no compatible driver".into()),
            result => GpuError::Vk {
                call: "vkCreateInstance",
                result,
            },
        })?;
        let mut instance = Self {
            entry,
            raw,
            messenger: None,
            log,
            debug_utils,
            validation: validate,
            surfaces,
        };
        if validate && debug_utils {
            let loader = ash::ext::debug_utils::Instance::new(&instance.entry, &instance.raw);
            // SAFETY: the instance is alive; the user data outlives the messenger.
            let m = unsafe { loader.create_debug_utils_messenger(&messenger_info, None) }
                .call("vkCreateDebugUtilsMessengerEXT")?;
            instance.messenger = Some(Messenger { loader, raw: m });
        }
        Ok(Arc::new(instance))
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: every device (which holds an Arc to this instance) is gone.
        unsafe {
            if let Some(m) = self.messenger.take() {
                m.loader.destroy_debug_utils_messenger(m.raw, None);
            }
            self.raw.destroy_instance(None);
        }
    }
}
