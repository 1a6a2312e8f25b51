//! GPU timestamps around passes, and around the dispatches inside a pass.

use std::cell::{Cell, RefCell};
use std::sync::Arc;

use ash::vk;

use super::handles::QueryPool;
use super::{Device, GpuError, VkResultExt};

/// One timed span: a pass, or a dispatch inside the pass `parent`.
struct Span {
    name: &'static str,
    parent: Option<usize>,
}

/// A pass's GPU time and those of the dispatches timed inside it.
#[derive(Clone, Debug, PartialEq)]
pub struct TimedPass {
    pub name: &'static str,
    pub ms: Option<f64>,
    pub dispatches: Vec<(&'static str, Option<f64>)>,
}

/// Two timestamps per span; `None` times where the queue has none. The
/// recording methods take `&self` so that a pass's recording closure can
/// time its own dispatches.
pub struct PassTimer {
    pool: Option<QueryPool>,
    period_ns: f64,
    spans: RefCell<Vec<Span>>,
    /// The pass being recorded, which new dispatch spans belong to.
    open: Cell<Option<usize>>,
    capacity: u32,
    device: Arc<Device>,
}

impl PassTimer {
    /// A timer for at most `max_spans` passes and dispatches per frame.
    pub fn new(device: &Arc<Device>, max_spans: u32) -> Result<Self, GpuError> {
        let capacity = max_spans * 2;
        let pool = match device.timestamp_period_ns {
            Some(_) => {
                let info = vk::QueryPoolCreateInfo::default()
                    .query_type(vk::QueryType::TIMESTAMP)
                    .query_count(capacity);
                // SAFETY: valid create info of plain values.
                Some(unsafe { QueryPool::create(device, &info, "pass timestamps") }?)
            }
            None => None,
        };
        Ok(Self {
            pool,
            period_ns: device.timestamp_period_ns.unwrap_or(0.0),
            spans: RefCell::new(Vec::new()),
            open: Cell::new(None),
            capacity,
            device: device.clone(),
        })
    }

    /// Starts a frame: resets the queries (outside any render pass).
    pub fn reset(&self, cmd: vk::CommandBuffer) {
        self.spans.borrow_mut().clear();
        self.open.set(None);
        if let Some(p) = &self.pool {
            // SAFETY: `cmd` is recording, outside a render pass.
            unsafe { self.device.raw.cmd_reset_query_pool(cmd, p.raw, 0, self.capacity) };
        }
    }

    /// Records one pass through `record`, inside a debug label and a
    /// timestamp pair, both named `name`.
    pub fn pass<T>(&self, cmd: vk::CommandBuffer, name: &'static str, record: impl FnOnce() -> T) -> T {
        self.device.begin_label(cmd, name);
        self.begin(cmd, name);
        let result = record();
        self.end(cmd);
        self.device.end_label(cmd);
        result
    }

    /// Records one dispatch of the pass being recorded through `record`,
    /// inside its own timestamp pair. Outside a pass it is not timed.
    ///
    /// `record` should include the dispatch's barriers: lavapipe takes a
    /// top-of-pipe timestamp when the commands before it are flushed, which
    /// a barrier does, so a span without one measures from the end of the
    /// previous dispatch's work rather than its own start.
    pub fn dispatch<T>(&self, cmd: vk::CommandBuffer, name: &'static str, record: impl FnOnce() -> T) -> T {
        let Some(parent) = self.open.get() else {
            return record();
        };
        let k = self.push(name, Some(parent));
        self.write(cmd, vk::PipelineStageFlags::TOP_OF_PIPE, 2 * k);
        let result = record();
        self.write(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, 2 * k + 1);
        result
    }

    pub fn begin(&self, cmd: vk::CommandBuffer, name: &'static str) {
        let k = self.push(name, None);
        self.open.set(Some(k as usize));
        self.write(cmd, vk::PipelineStageFlags::TOP_OF_PIPE, 2 * k);
    }

    pub fn end(&self, cmd: vk::CommandBuffer) {
        let k = self.open.take().expect("end() follows begin()") as u32;
        self.write(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, 2 * k + 1);
    }

    fn push(&self, name: &'static str, parent: Option<usize>) -> u32 {
        let mut spans = self.spans.borrow_mut();
        let k = spans.len() as u32;
        assert!(k < self.capacity / 2, "more spans timed than the pool holds");
        spans.push(Span { name, parent });
        k
    }

    fn write(&self, cmd: vk::CommandBuffer, stage: vk::PipelineStageFlags, query: u32) {
        if let Some(p) = &self.pool {
            // SAFETY: `query` was reset in this command buffer (`reset`)
            // and is below the pool's capacity (`push`).
            unsafe { self.device.raw.cmd_write_timestamp(cmd, stage, p.raw, query) };
        }
    }

    /// Milliseconds per pass of the frame just waited for.
    pub fn read(&self) -> Result<Vec<(&'static str, Option<f64>)>, GpuError> {
        Ok(self.read_passes()?.into_iter().map(|p| (p.name, p.ms)).collect())
    }

    /// Milliseconds per pass and per dispatch of the frame just waited for.
    pub fn read_passes(&self) -> Result<Vec<TimedPass>, GpuError> {
        let spans = self.spans.borrow();
        let ms = self.span_ms(spans.len())?;
        let mut passes: Vec<TimedPass> = Vec::new();
        let mut index = vec![0; spans.len()];
        for (k, s) in spans.iter().enumerate() {
            match s.parent {
                None => {
                    index[k] = passes.len();
                    passes.push(TimedPass {
                        name: s.name,
                        ms: ms[k],
                        dispatches: Vec::new(),
                    });
                }
                Some(p) => passes[index[p]].dispatches.push((s.name, ms[k])),
            }
        }
        Ok(passes)
    }

    fn span_ms(&self, n: usize) -> Result<Vec<Option<f64>>, GpuError> {
        let Some(p) = &self.pool else {
            return Ok(vec![None; n]);
        };
        if n == 0 {
            return Ok(Vec::new());
        }
        let mut data = vec![0u64; 2 * n];
        // SAFETY: the frame's fence was waited for, so all queries are available.
        unsafe {
            self.device.raw.get_query_pool_results(
                p.raw,
                0,
                &mut data,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .call("vkGetQueryPoolResults")?;
        Ok((0..n)
            .map(|k| Some(data[2 * k + 1].saturating_sub(data[2 * k]) as f64 * self.period_ns * 1e-6))
            .collect())
    }
}
