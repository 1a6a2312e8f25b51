//! The scene's vertex and index buffers, uploaded once through staging.

use std::sync::Arc;

use ash::vk;
use glam::DVec3;

use crate::gpu::barrier::Access;
use crate::gpu::commands::CommandContext;
use crate::gpu::{Buffer, BufferDesc, Device, GpuError};
use crate::scene::Scene;

pub struct Geometry {
    pub positions: Buffer,
    pub normals: Buffer,
    pub indices: Buffer,
    /// Bytes copied to the GPU: lets tests check that an edit re-uploads no
    /// geometry.
    pub bytes_uploaded: u64,
}

impl Geometry {
    /// Uploads the scene with positions relative to `origin` (the scene
    /// centre unless a comparison asks for plain world coordinates).
    pub fn upload(device: &Arc<Device>, ctx: &CommandContext, scene: &Scene, origin: DVec3) -> Result<Self, GpuError> {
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
        let parts: [(&[u8], vk::BufferUsageFlags, &str); 3] = [
            (bytemuck::cast_slice(positions), v, "vertex positions"),
            (bytemuck::cast_slice(&scene.normals), v, "vertex normals"),
            (
                bytemuck::cast_slice(&scene.indices),
                vk::BufferUsageFlags::INDEX_BUFFER,
                "indices",
            ),
        ];
        let bytes_uploaded = parts.iter().map(|p| p.0.len() as u64).sum();
        let mut staging = Vec::new();
        let mut gpu = Vec::new();
        ctx.begin()?;
        for (bytes, usage, name) in parts {
            let s = Buffer::with_data(
                device,
                bytes,
                vk::BufferUsageFlags::TRANSFER_SRC,
                &format!("{name} staging"),
            )?;
            let g = Buffer::new(
                device,
                BufferDesc::new_gpu_only(bytes.len() as u64, usage | vk::BufferUsageFlags::TRANSFER_DST),
                name,
            )?;
            let region = [vk::BufferCopy::default().size(bytes.len().max(4) as u64)];
            // SAFETY: both buffers are alive until the wait below; sizes match.
            unsafe { device.raw.cmd_copy_buffer(ctx.cmd, s.raw, g.raw, &region) };
            staging.push(s);
            gpu.push(g);
        }
        // Vertex input reads come after the copies.
        let b = [vk::MemoryBarrier::default()
            .src_access_mask(Access::TransferWrite.access())
            .dst_access_mask(vk::AccessFlags::VERTEX_ATTRIBUTE_READ | vk::AccessFlags::INDEX_READ)];
        // SAFETY: `ctx.cmd` is recording.
        unsafe {
            device.raw.cmd_pipeline_barrier(
                ctx.cmd,
                vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::VERTEX_INPUT,
                vk::DependencyFlags::empty(),
                &b,
                &[],
                &[],
            )
        };
        ctx.submit_and_wait()?;
        drop(staging);
        let mut it = gpu.into_iter();
        let (positions, normals, indices) = (it.next().unwrap(), it.next().unwrap(), it.next().unwrap());
        Ok(Self {
            positions,
            normals,
            indices,
            bytes_uploaded,
        })
    }
}
