//! Every pass's descriptor interface, written once. build.rs includes this
//! file and writes each table as a GLSL header (`NAME_interface.glsl`:
//! binding numbers, the constants Rust and GLSL share, the specialization
//! bits); the passes build their set layouts and writes from the same
//! slots (src/render/bound_set.rs). A binding number or constant therefore
//! has one definition, and a slot a shader names that the table lacks is a
//! build error. Plain data with no imports, so that build.rs can use it.

/// What a slot holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resource {
    UniformBuffer,
    StorageBuffer,
    SampledImage,
    Sampler,
    StorageImage,
}

/// The shader stages that read a slot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stages {
    Vertex,
    Fragment,
    Graphics,
    Compute,
}

/// One binding of set 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Slot {
    /// `BINDING_<name>` in GLSL.
    pub name: &'static str,
    pub binding: u32,
    pub resource: Resource,
    pub stages: Stages,
}

const fn slot(name: &'static str, binding: u32, resource: Resource, stages: Stages) -> Slot {
    Slot {
        name,
        binding,
        resource,
        stages,
    }
}

/// The descriptor interface of one or more shaders.
pub struct Interface {
    /// The header's name: `NAME_interface.glsl`.
    pub name: &'static str,
    pub slots: &'static [Slot],
    /// Lists of `const uint` in GLSL, `pub const u32` here.
    pub constants: &'static [&'static [(&'static str, u32)]],
    /// Bits of the specialization word (constant id 0) the shaders switch
    /// code on; where there are any, the header declares the word.
    pub spec: &'static [(&'static str, u32)],
}

/// `pub const NAME: u32` for each, and the list `$list` of (name, value)
/// that build.rs writes into the header.
macro_rules! shared_constants {
    ($list:ident: $($name:ident = $value:expr),* $(,)?) => {
        $(pub const $name: u32 = $value;)*
        pub const $list: &[(&str, u32)] = &[$((stringify!($name), $name)),*];
    };
}

/// The G-buffer pass (shaders/gbuffer.vert, gbuffer.frag).
pub mod gbuffer {
    use super::{slot, Interface, Resource::*, Slot, Stages::*};

    pub const CAMERA: Slot = slot("CAMERA", 0, UniformBuffer, Graphics);
    pub const TRANSFER_ARRAY: Slot = slot("TRANSFER_ARRAY", 1, SampledImage, Fragment);
    pub const TRANSFER_SAMPLER: Slot = slot("TRANSFER_SAMPLER", 2, Sampler, Fragment);
    pub const CURVES: Slot = slot("CURVES", 3, StorageBuffer, Fragment);
    /// The object records, where objects are fed indirectly.
    pub const RECORDS: Slot = slot("RECORDS", 4, StorageBuffer, Vertex);
    pub const IMAGE_TEXTURE: Slot = slot("IMAGE_TEXTURE", 5, SampledImage, Fragment);
    pub const IMAGE_SAMPLER: Slot = slot("IMAGE_SAMPLER", 6, Sampler, Fragment);
    pub const TEXTURE_RECORDS: Slot = slot("TEXTURE_RECORDS", 7, StorageBuffer, Fragment);
    pub const CONTOURS: Slot = slot("CONTOURS", 8, StorageBuffer, Fragment);

    shared_constants!(TRANSFER:
        // Where an object's intensity before ω comes from (its record's
        // `transfer`).
        TRANSFER_NONE = 0,
        TRANSFER_TEXTURE = 1,
        TRANSFER_GRAY = 2,
        TRANSFER_ANALYTIC = 3,
        // The layer holds the final intensity, levels(ω(γ(p))), baked.
        BAKED_OMEGA = 4,
        // γ(p) = p; the layer (RGBA) is a colour ramp over levels(ω(p)).
        TRANSFER_RAMP = 5,
        // The RGBA layer holds ramp(levels(ω(p))) whole.
        BAKED_RAMP = 6,
    );

    shared_constants!(OMEGA:
        // Which ω the record's `formula` (or the probe's) asks for.
        OMEGA_CANONICAL = 0,
        OMEGA_PAPER_LISTING = 1,
    );

    shared_constants!(SPEC:
        // Bits 0–1: the pipeline's shading model.
        SPEC_MODEL = 3,
        MODEL_GRADIENT = 0,
        MODEL_PHONG = 1,
        MODEL_CEL = 2,
        MODEL_GOOCH = 3,
        // Resources some object of the scene uses; without the bit the
        // code that reads them is compiled out by the driver.
        SPEC_TRANSFER = 4,
        SPEC_CURVES = 8,
        SPEC_TEXTURE = 16,
        SPEC_CONTOURS = 32,
        SPEC_PAPER_LISTING = 64,
    );

    pub const INTERFACE: Interface = Interface {
        name: "gbuffer",
        slots: &[
            CAMERA,
            TRANSFER_ARRAY,
            TRANSFER_SAMPLER,
            CURVES,
            RECORDS,
            IMAGE_TEXTURE,
            IMAGE_SAMPLER,
            TEXTURE_RECORDS,
            CONTOURS,
        ],
        constants: &[TRANSFER, OMEGA],
        spec: SPEC,
    };
}

/// The display composite (shaders/display.comp) and the fused enhancement
/// forms that include it (enhance_fused.comp, enhance_columns.comp).
pub mod display {
    use super::{slot, Interface, Resource::*, Slot, Stages::*};

    pub const INTENSITY: Slot = slot("INTENSITY", 0, SampledImage, Compute);
    pub const ID: Slot = slot("ID", 1, SampledImage, Compute);
    pub const OUTPUT: Slot = slot("OUTPUT", 2, StorageImage, Compute);
    pub const FACTOR: Slot = slot("FACTOR", 3, StorageImage, Compute);
    pub const SELECTION: Slot = slot("SELECTION", 4, StorageBuffer, Compute);
    /// The normal target (the packed one in the run form).
    pub const NORMAL: Slot = slot("NORMAL", 5, SampledImage, Compute);
    pub const DEPTH: Slot = slot("DEPTH", 6, SampledImage, Compute);
    /// The run form's horizontal blur (enhance_rows.comp).
    pub const ROWS: Slot = slot("ROWS", 7, StorageBuffer, Compute);

    shared_constants!(SPEC:
        // Some object is selected: tint it.
        SPEC_HIGHLIGHT = 1,
        // The intensity target holds a colour.
        SPEC_COLOR = 2,
        // The fused forms also store the factor (for read-back).
        SPEC_FACTOR = 4,
    );

    pub const INTERFACE: Interface = Interface {
        name: "display",
        slots: &[INTENSITY, ID, OUTPUT, FACTOR, SELECTION, NORMAL, DEPTH, ROWS],
        constants: &[],
        spec: SPEC,
    };
}

/// The separate enhancement's combine dispatch (shaders/enhance.comp).
pub mod enhance {
    use super::{slot, Interface, Resource::*, Slot, Stages::*};

    pub const ID: Slot = slot("ID", 0, SampledImage, Compute);
    pub const NORMAL: Slot = slot("NORMAL", 1, SampledImage, Compute);
    pub const DEPTH: Slot = slot("DEPTH", 2, SampledImage, Compute);
    pub const FACTOR: Slot = slot("FACTOR", 3, StorageImage, Compute);
    pub const BLURRED: Slot = slot("BLURRED", 4, StorageImage, Compute);

    pub const INTERFACE: Interface = Interface {
        name: "enhance",
        slots: &[ID, NORMAL, DEPTH, FACTOR, BLURRED],
        constants: &[],
        spec: &[],
    };
}

/// The separate path's blur (shaders/enhance_blur.comp): from the depth
/// target, or from the previous axis's image.
pub mod blur {
    use super::{slot, Interface, Resource::*, Slot, Stages::*};

    pub const SRC_DEPTH: Slot = slot("SRC_DEPTH", 0, SampledImage, Compute);
    pub const SRC: Slot = slot("SRC", 0, StorageImage, Compute);
    pub const DST: Slot = slot("DST", 1, StorageImage, Compute);

    pub const INTERFACE: Interface = Interface {
        name: "blur",
        slots: &[SRC_DEPTH, SRC, DST],
        constants: &[],
        spec: &[],
    };
}

/// The run form's horizontal blur (shaders/enhance_rows.comp).
pub mod blur_rows {
    use super::{slot, Interface, Resource::*, Slot, Stages::*};

    pub const DEPTH: Slot = slot("DEPTH", 0, SampledImage, Compute);
    pub const ROWS: Slot = slot("ROWS", 1, StorageBuffer, Compute);

    pub const INTERFACE: Interface = Interface {
        name: "blur_rows",
        slots: &[DEPTH, ROWS],
        constants: &[],
        spec: &[],
    };
}

/// The ω probe (shaders/omega_eval.comp).
pub mod omega_eval {
    use super::{slot, Interface, Resource::*, Slot, Stages::*};

    pub const INPUTS: Slot = slot("INPUTS", 0, StorageBuffer, Compute);
    pub const OUTPUTS: Slot = slot("OUTPUTS", 1, StorageBuffer, Compute);

    shared_constants!(SPEC:
        SPEC_PAPER_LISTING = 1,
    );

    pub const INTERFACE: Interface = Interface {
        name: "omega_eval",
        slots: &[INPUTS, OUTPUTS],
        constants: &[super::gbuffer::OMEGA],
        spec: SPEC,
    };
}

/// Every interface, for build.rs.
pub const ALL: &[&Interface] = &[
    &gbuffer::INTERFACE,
    &display::INTERFACE,
    &enhance::INTERFACE,
    &blur::INTERFACE,
    &blur_rows::INTERFACE,
    &omega_eval::INTERFACE,
];

/// The GLSL header of `interface`.
pub fn glsl_header(interface: &Interface) -> String {
    let mut s = format!(
        "// Generated by build.rs from src/render/interface.rs ({}); do not edit.\n",
        interface.name
    );
    for slot in interface.slots {
        s += &format!("#define BINDING_{} {}\n", slot.name, slot.binding);
    }
    for (name, value) in interface.constants.iter().flat_map(|c| c.iter()).chain(interface.spec) {
        s += &format!("const uint {name} = {value}u;\n");
    }
    if !interface.spec.is_empty() {
        // A private global rather than a constant: naga keeps its
        // initializer as one OpConstant, which build.rs turns into the
        // specialization constant (build/shader_compiler.rs).
        s += &format!(
            "uint spec_features = {}u;\nbool spec(uint bits) {{\n    return (spec_features & bits) != 0u;\n}}\n",
            SPEC_SENTINEL
        );
    }
    s
}

/// See `promote_spec_constant` in build/shader_compiler.rs.
pub const SPEC_SENTINEL: u32 = 0x5EC0_F00D;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bindings_are_unique_within_a_resource_kind_and_names_everywhere() {
        for i in ALL {
            for (k, a) in i.slots.iter().enumerate() {
                for b in &i.slots[k + 1..] {
                    assert_ne!(a.name, b.name, "{}", i.name);
                    // Two slots may share a number only as alternatives
                    // (blur: depth texture or storage image at 0).
                    if a.binding == b.binding {
                        assert_ne!(a.resource, b.resource, "{}: {} and {}", i.name, a.name, b.name);
                    }
                }
            }
        }
    }

    #[test]
    fn header_declares_slots_constants_and_the_word() {
        let h = glsl_header(&gbuffer::INTERFACE);
        assert!(h.contains("#define BINDING_CONTOURS 8\n"));
        assert!(h.contains("const uint BAKED_RAMP = 6u;\n"));
        assert!(h.contains("const uint SPEC_TEXTURE = 16u;\n"));
        assert!(h.contains(&format!("uint spec_features = {SPEC_SENTINEL}u;")));
        assert!(!glsl_header(&enhance::INTERFACE).contains("spec_features"));
    }
}
