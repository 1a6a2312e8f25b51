//! Pipeline statistics per pass (`--stats`): one PIPELINE_STATISTICS query
//! around each pass, over the region its timestamps time. Only a renderer
//! built with statistics has this pool, and only a device opened with
//! `Profiling::statistics` can make one.

use std::cell::Cell;
use std::sync::Arc;

use ash::vk;
use serde::Serialize;

use super::handles::QueryPool;
use super::{Device, GpuError, VkResultExt};

type Flag = vk::QueryPipelineStatisticFlags;

/// The counters asked for. Results come one u64 per bit in increasing bit
/// order (IA verts 0x1, IA prims 0x2, VS 0x4, clip inv 0x20, clip prims
/// 0x40, FS 0x80, CS 0x400), which [`PipelineStatistics::from_results`]
/// follows.
pub const COUNTED: Flag = Flag::from_raw(
    Flag::INPUT_ASSEMBLY_VERTICES.as_raw()
        | Flag::INPUT_ASSEMBLY_PRIMITIVES.as_raw()
        | Flag::VERTEX_SHADER_INVOCATIONS.as_raw()
        | Flag::CLIPPING_INVOCATIONS.as_raw()
        | Flag::CLIPPING_PRIMITIVES.as_raw()
        | Flag::FRAGMENT_SHADER_INVOCATIONS.as_raw()
        | Flag::COMPUTE_SHADER_INVOCATIONS.as_raw(),
);

/// Values per query: one per bit of [`COUNTED`].
const VALUES: usize = COUNTED.as_raw().count_ones() as usize;

/// What one pass did, as the device counts it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct PipelineStatistics {
    pub input_vertices: u64,
    pub input_primitives: u64,
    pub vertex_invocations: u64,
    pub clipping_invocations: u64,
    pub clipping_primitives: u64,
    pub fragment_invocations: u64,
    pub compute_invocations: u64,
}

impl PipelineStatistics {
    /// One query's values, in the order of [`COUNTED`]'s bits.
    pub fn from_results(v: &[u64; VALUES]) -> Self {
        Self {
            input_vertices: v[0],
            input_primitives: v[1],
            vertex_invocations: v[2],
            clipping_invocations: v[3],
            clipping_primitives: v[4],
            fragment_invocations: v[5],
            compute_invocations: v[6],
        }
    }
}

/// One statistics query per pass of a frame.
pub struct PassStatistics {
    pool: QueryPool,
    /// Queries begun this frame, one per pass.
    begun: Cell<u32>,
    capacity: u32,
    device: Arc<Device>,
}

impl PassStatistics {
    /// A pool for at most `max_passes` passes per frame.
    pub fn new(device: &Arc<Device>, max_passes: u32) -> Result<Self, GpuError> {
        if !device.profiling.statistics {
            return Err(GpuError::Misuse(
                "pipeline statistics need a device opened with Profiling::statistics",
            ));
        }
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::PIPELINE_STATISTICS)
            .query_count(max_passes)
            .pipeline_statistics(COUNTED);
        // SAFETY: valid create info; pipelineStatisticsQuery is enabled on
        // this device (checked above).
        let pool = unsafe { QueryPool::create(device, &info, "pass statistics") }?;
        Ok(Self {
            pool,
            begun: Cell::new(0),
            capacity: max_passes,
            device: device.clone(),
        })
    }

    /// Starts a frame: resets the queries (outside any render pass).
    pub fn reset(&self, cmd: vk::CommandBuffer) {
        self.begun.set(0);
        // SAFETY: `cmd` is recording, outside a render pass.
        unsafe {
            self.device
                .raw
                .cmd_reset_query_pool(cmd, self.pool.raw, 0, self.capacity)
        };
    }

    /// Records one pass through `record` inside its own query. The query
    /// must begin and end outside render passes, so `record` begins and
    /// ends any render pass it needs.
    pub fn pass<T>(&self, cmd: vk::CommandBuffer, record: impl FnOnce() -> T) -> T {
        let query = self.begun.get();
        assert!(query < self.capacity, "more passes than the pool holds");
        self.begun.set(query + 1);
        // SAFETY: `query` was reset in this command buffer and is below the
        // capacity; no other statistics query is active (passes follow one
        // another).
        unsafe {
            self.device
                .raw
                .cmd_begin_query(cmd, self.pool.raw, query, vk::QueryControlFlags::empty())
        };
        let result = record();
        // SAFETY: ends the query begun above, in the same command buffer.
        unsafe { self.device.raw.cmd_end_query(cmd, self.pool.raw, query) };
        result
    }

    /// Each pass's statistics of the frame just waited for, in the order
    /// they were recorded.
    pub fn read(&self) -> Result<Vec<PipelineStatistics>, GpuError> {
        let begun = self.begun.get() as usize;
        if begun == 0 {
            return Ok(Vec::new());
        }
        let mut data = vec![[0u64; VALUES]; begun];
        // SAFETY: the frame's fence was waited for, so every query begun in
        // it is available; each element holds one query's values.
        unsafe {
            self.device.raw.get_query_pool_results(
                self.pool.raw,
                0,
                &mut data,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .call("vkGetQueryPoolResults")?;
        Ok(data.iter().map(PipelineStatistics::from_results).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seven_counters_in_increasing_bit_order() {
        assert_eq!(VALUES, 7);
        assert_eq!(COUNTED.as_raw(), 0x1 | 0x2 | 0x4 | 0x20 | 0x40 | 0x80 | 0x400);
        let s = PipelineStatistics::from_results(&[1, 2, 3, 4, 5, 6, 7]);
        assert_eq!(
            s,
            PipelineStatistics {
                input_vertices: 1,
                input_primitives: 2,
                vertex_invocations: 3,
                clipping_invocations: 4,
                clipping_primitives: 5,
                fragment_invocations: 6,
                compute_invocations: 7,
            }
        );
    }
}
