//! The scene's vertex and index buffers, uploaded once through staging.

use std::sync::Arc;

use ash::vk;
use glam::DVec3;

use crate::gpu::commands::{upload_device_local, CommandContext};
use crate::gpu::{Buffer, Device, GpuError};
use crate::scene::Scene;

pub struct Geometry {
    pub positions: Buffer,
    /// Only when normal edges or a normal-based shading model need them.
    pub normals: Option<Buffer>,
    /// Bytes copied to the GPU: the scene is uploaded once, and edits that
    /// only change feature sets must leave this alone.
    pub bytes_uploaded: u64,
    pub indices: Buffer,
}

impl Geometry {
    /// Uploads the scene with positions relative to `origin` (the scene
    /// centre unless a comparison asks for plain world coordinates).
    pub fn upload(
        device: &Arc<Device>,
        ctx: &CommandContext,
        scene: &Scene,
        origin: DVec3,
        with_normals: bool,
    ) -> Result<Self, GpuError> {
        let v = vk::BufferUsageFlags::VERTEX_BUFFER;
        let moved: Vec<[f32; 3]>;
        let positions: &[[f32; 3]] = if origin == scene.centre {
            &scene.positions
        } else {
            moved = (0..scene.positions.len() as u32)
                .map(|k| (scene.world_position(k) - origin).as_vec3().to_array())
                .collect();
            &moved
        };
        let mut parts: Vec<(&[u8], vk::BufferUsageFlags, &str)> = vec![
            (bytemuck::cast_slice(positions), v, "vertex positions"),
            (
                bytemuck::cast_slice(&scene.indices),
                vk::BufferUsageFlags::INDEX_BUFFER,
                "indices",
            ),
        ];
        if with_normals {
            parts.push((bytemuck::cast_slice(&scene.normals), v, "vertex normals"));
        }
        let bytes_uploaded = parts.iter().map(|p| p.0.len() as u64).sum();
        let gpu = upload_device_local(device, ctx, &parts)?;
        let mut it = gpu.into_iter();
        let (positions, indices) = (it.next().expect("uploaded"), it.next().expect("uploaded"));
        Ok(Self {
            positions,
            indices,
            normals: it.next(),
            bytes_uploaded,
        })
    }
}
