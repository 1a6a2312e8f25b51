//! Indirect drawing (`ObjectFeed::Indirect`): every object's 112-byte record
//! in one storage buffer, read by the vertex shader at the instance index,
//! and the draws of all objects as `VkDrawIndexedIndirectCommand`s with
//! firstInstance = the object's index, grouped by shading model so that the
//! G-buffer pass records one `vkCmdDrawIndexedIndirect` per pipeline.
//!
//! Recording then costs the same for 10 objects or 100,000. Edits touch
//! the buffers, not the command buffer: a feature-set edit rewrites its
//! object's record, a visibility change its commands' instance counts, and
//! a change of shading model (which reorders the groups) the commands.
//! Both buffers are host-visible: frames are waited for, so the CPU writes
//! between them.

use std::mem::size_of;
use std::sync::Arc;

use ash::vk;
use bytemuck::{Pod, Zeroable};

use crate::gpu::{Buffer, BufferDesc, Device, GpuError};
use crate::scene::Scene;
use crate::shading::ShadingModel;

use super::gpu_types::ObjectPush;

/// `VkDrawIndexedIndirectCommand`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct IndexedIndirect {
    pub index_count: u32,
    /// 1 for a visible object, 0 for a hidden one.
    pub instance_count: u32,
    pub first_index: u32,
    pub vertex_offset: i32,
    /// The object's index: its record in the storage buffer.
    pub first_instance: u32,
}

const _: () = assert!(size_of::<IndexedIndirect>() == 20);
const RECORD: usize = size_of::<ObjectPush>();
const COMMAND: usize = size_of::<IndexedIndirect>();

/// One `vkCmdDrawIndexedIndirect`: a shading model's commands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModelRange {
    pub model: ShadingModel,
    pub first: u32,
    pub count: u32,
}

pub struct ObjectFeedBuffers {
    pub records: Buffer,
    pub commands: Buffer,
    /// The draws of each shading model in use, in drawing order.
    pub ranges: Vec<ModelRange>,
    /// Per object: its first command and how many it has.
    object_commands: Vec<(u32, u32)>,
    /// Bytes the CPU has written to the records and to the commands.
    pub record_bytes: u64,
    pub command_bytes: u64,
}

/// The commands of every object in `order`, and each model's range.
fn commands(
    scene: &Scene,
    models: &[ShadingModel],
    order: &[u32],
    visible: &[bool],
) -> (Vec<IndexedIndirect>, Vec<ModelRange>, Vec<(u32, u32)>) {
    let mut list = Vec::new();
    let mut ranges: Vec<ModelRange> = Vec::new();
    let mut per_object = vec![(0, 0); scene.objects.len()];
    for &k in order {
        let (obj, model) = (&scene.objects[k as usize], models[k as usize]);
        let first = list.len() as u32;
        match ranges.last_mut() {
            Some(r) if r.model == model => r.count += obj.draws.len() as u32,
            _ => ranges.push(ModelRange {
                model,
                first,
                count: obj.draws.len() as u32,
            }),
        }
        per_object[k as usize] = (first, obj.draws.len() as u32);
        list.extend(obj.draws.iter().map(|d| IndexedIndirect {
            index_count: d.index_count,
            instance_count: u32::from(visible[k as usize]),
            first_index: d.first_index,
            vertex_offset: 0,
            first_instance: k,
        }));
    }
    ranges.retain(|r| r.count > 0);
    (list, ranges, per_object)
}

impl ObjectFeedBuffers {
    /// The buffers for `scene` drawn in `order` (grouped by model).
    pub fn new(
        device: &Arc<Device>,
        scene: &Scene,
        pushes: &[ObjectPush],
        models: &[ShadingModel],
        order: &[u32],
        visible: &[bool],
    ) -> Result<Self, GpuError> {
        let (list, ranges, object_commands) = commands(scene, models, order, visible);
        // A buffer may not be empty: a scene without draws gets one unused slot.
        let records = Buffer::new(
            device,
            BufferDesc::new_upload(
                (pushes.len().max(1) * RECORD) as u64,
                vk::BufferUsageFlags::STORAGE_BUFFER,
            ),
            "object records",
        )?;
        let commands = Buffer::new(
            device,
            BufferDesc::new_upload(
                (list.len().max(1) * COMMAND) as u64,
                vk::BufferUsageFlags::INDIRECT_BUFFER,
            ),
            "indirect draw commands",
        )?;
        let mut feed = Self {
            records,
            commands,
            ranges,
            object_commands,
            record_bytes: 0,
            command_bytes: 0,
        };
        feed.write_records(0, pushes)?;
        feed.write_commands(0, &list)?;
        Ok(feed)
    }

    fn write_records(&mut self, first: usize, pushes: &[ObjectPush]) -> Result<(), GpuError> {
        let bytes: &[u8] = bytemuck::cast_slice(pushes);
        self.records.write(first * RECORD, bytes)?;
        self.record_bytes += bytes.len() as u64;
        Ok(())
    }

    fn write_commands(&mut self, first: usize, list: &[IndexedIndirect]) -> Result<(), GpuError> {
        let bytes: &[u8] = bytemuck::cast_slice(list);
        self.commands.write(first * COMMAND, bytes)?;
        self.command_bytes += bytes.len() as u64;
        Ok(())
    }

    /// Rewrites object `k`'s record alone.
    pub fn set_record(&mut self, k: usize, push: &ObjectPush) -> Result<(), GpuError> {
        self.write_records(k, std::slice::from_ref(push))
    }

    /// Rewrites the instance counts of object `k`'s commands.
    pub fn set_visible(&mut self, scene: &Scene, k: usize, visible: bool) -> Result<(), GpuError> {
        let (first, count) = self.object_commands[k];
        let list: Vec<IndexedIndirect> = scene.objects[k]
            .draws
            .iter()
            .map(|d| IndexedIndirect {
                index_count: d.index_count,
                instance_count: u32::from(visible),
                first_index: d.first_index,
                vertex_offset: 0,
                first_instance: k as u32,
            })
            .collect();
        debug_assert_eq!(list.len() as u32, count);
        self.write_commands(first as usize, &list)
    }

    /// Rewrites every command, for a new drawing order (a shading model
    /// changed). The number of commands stays: each object keeps its draws.
    pub fn set_order(
        &mut self,
        scene: &Scene,
        models: &[ShadingModel],
        order: &[u32],
        visible: &[bool],
    ) -> Result<(), GpuError> {
        let (list, ranges, object_commands) = commands(scene, models, order, visible);
        self.ranges = ranges;
        self.object_commands = object_commands;
        self.write_commands(0, &list)
    }

    pub fn command_stride() -> u32 {
        COMMAND as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::default_scene::default_scene;

    #[test]
    fn commands_group_models_and_name_their_object() {
        use ShadingModel::*;
        let scene = default_scene();
        let n = scene.objects.len();
        let models: Vec<ShadingModel> = (0..n).map(|k| if k % 3 == 0 { Phong } else { Gradient }).collect();
        let order = super::super::gbuffer_pass::draw_order(&models);
        let mut visible = vec![true; n];
        visible[4] = false;
        let (list, ranges, per_object) = commands(&scene, &models, &order, &visible);
        let draws: usize = scene.objects.iter().map(|o| o.draws.len()).sum();
        assert_eq!(list.len(), draws);
        assert_eq!(ranges.iter().map(|r| r.model).collect::<Vec<_>>(), [Gradient, Phong]);
        assert_eq!(ranges.iter().map(|r| r.count as usize).sum::<usize>(), draws);
        for (k, &(first, count)) in per_object.iter().enumerate() {
            let cmds = &list[first as usize..(first + count) as usize];
            assert!(cmds.iter().all(|c| c.first_instance == k as u32));
            assert!(cmds.iter().all(|c| c.instance_count == u32::from(k != 4)));
            let r = ranges.iter().find(|r| r.model == models[k]).unwrap();
            assert!(first >= r.first && first + count <= r.first + r.count);
        }
    }
}
