//! GPU timestamps around passes, and around the dispatches inside a pass.

use std::cell::{Cell, RefCell};
use std::sync::Arc;

use ash::vk;

use super::device::Calibration;
use super::handles::QueryPool;
use super::statistics::{PassStatistics, PipelineStatistics};
use super::{Device, GpuError, VkResultExt};

/// One timed span: a pass, or a dispatch inside the pass `parent`.
struct Span {
    name: &'static str,
    parent: Option<usize>,
}

/// One span's two timestamps as the device wrote them, in ticks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SpanTicks {
    pub name: &'static str,
    /// Whether it is a dispatch inside the pass before it.
    pub dispatch: bool,
    pub begin: u64,
    pub end: u64,
}

/// Maps device ticks to CLOCK_MONOTONIC ns through a calibration: the
/// distance from the calibrated tick is taken modulo the queue's valid
/// bits, as a signed number, so a counter that wrapped between the two
/// readings still maps to the right side.
pub fn host_ns(ticks: u64, calibration: &Calibration, period_ns: f64, valid_bits: u32) -> u64 {
    let bits = valid_bits.clamp(1, 64);
    let delta = ticks.wrapping_sub(calibration.device_ticks);
    // Sign-extend a `bits`-wide difference.
    let shift = 64 - bits;
    let signed = ((delta << shift) as i64) >> shift;
    (calibration.host_ns as i128 + (signed as f64 * period_ns).round() as i128).max(0) as u64
}

/// A pass's GPU time and those of the dispatches timed inside it.
#[derive(Clone, Debug, PartialEq)]
pub struct TimedPass {
    pub name: &'static str,
    pub ms: Option<f64>,
    pub dispatches: Vec<(&'static str, Option<f64>)>,
    /// Where the timer counts them ([`PassTimer::with_statistics`]).
    pub statistics: Option<PipelineStatistics>,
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
    /// Whether dispatches get debug labels of their own (passes always do).
    labels: bool,
    /// A pipeline-statistics query around each pass, where asked for.
    statistics: Option<PassStatistics>,
    device: Arc<Device>,
}

impl PassTimer {
    /// A timer for at most `max_spans` passes and dispatches per frame;
    /// `labels` also labels each dispatch.
    pub fn new(device: &Arc<Device>, max_spans: u32, labels: bool) -> Result<Self, GpuError> {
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
            labels,
            statistics: None,
            device: device.clone(),
        })
    }

    /// Also counts each pass's pipeline statistics, over what its
    /// timestamps time.
    pub fn with_statistics(mut self, statistics: PassStatistics) -> Self {
        self.statistics = Some(statistics);
        self
    }

    /// Whether passes are counted ([`PassTimer::with_statistics`]).
    pub fn counts_statistics(&self) -> bool {
        self.statistics.is_some()
    }

    /// Starts a frame: resets the queries (outside any render pass).
    pub fn reset(&self, cmd: vk::CommandBuffer) {
        self.spans.borrow_mut().clear();
        self.open.set(None);
        if let Some(s) = &self.statistics {
            s.reset(cmd);
        }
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
        let result = match &self.statistics {
            Some(s) => s.pass(cmd, record),
            None => record(),
        };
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
        if self.labels {
            self.device.begin_label(cmd, name);
        }
        let k = self.push(name, Some(parent));
        self.write(cmd, vk::PipelineStageFlags::TOP_OF_PIPE, 2 * k);
        let result = record();
        self.write(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, 2 * k + 1);
        if self.labels {
            self.device.end_label(cmd);
        }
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
        // One query per pass, in the order the passes were recorded.
        let mut counted = match &self.statistics {
            Some(s) => s.read()?.into_iter().map(Some).collect(),
            None => Vec::new(),
        }
        .into_iter();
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
                        statistics: counted.next().flatten(),
                    });
                }
                Some(p) => passes[index[p]].dispatches.push((s.name, ms[k])),
            }
        }
        Ok(passes)
    }

    /// The raw timestamps of the frame just waited for, in recording
    /// order; empty where the queue has none.
    pub fn read_ticks(&self) -> Result<Vec<SpanTicks>, GpuError> {
        let spans = self.spans.borrow();
        let data = match &self.pool {
            Some(_) => self.results(spans.len())?,
            None => return Ok(Vec::new()),
        };
        Ok(spans
            .iter()
            .zip(data.chunks_exact(2))
            .map(|(s, t)| SpanTicks {
                name: s.name,
                dispatch: s.parent.is_some(),
                begin: t[0],
                end: t[1],
            })
            .collect())
    }

    fn span_ms(&self, n: usize) -> Result<Vec<Option<f64>>, GpuError> {
        if self.pool.is_none() {
            return Ok(vec![None; n]);
        }
        let data = self.results(n)?;
        Ok((0..n)
            .map(|k| Some(data[2 * k + 1].saturating_sub(data[2 * k]) as f64 * self.period_ns * 1e-6))
            .collect())
    }

    /// Two timestamps for each of the first `n` spans.
    fn results(&self, n: usize) -> Result<Vec<u64>, GpuError> {
        let Some(p) = &self.pool else {
            return Ok(Vec::new());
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
        Ok(data)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cal(device_ticks: u64, host_ns: u64) -> Calibration {
        Calibration {
            device_ticks,
            host_ns,
            max_deviation_ns: 1,
        }
    }

    #[test]
    fn ticks_map_through_the_calibration_on_both_sides() {
        let c = cal(1_000, 5_000_000);
        assert_eq!(host_ns(1_000, &c, 1.0, 64), 5_000_000);
        assert_eq!(host_ns(1_500, &c, 1.0, 64), 5_000_500);
        assert_eq!(host_ns(500, &c, 1.0, 64), 4_999_500);
        // 52.08 ns ticks (a 19.2 MHz counter).
        assert_eq!(host_ns(1_100, &c, 52.08, 64), 5_005_208);
    }

    #[test]
    fn a_counter_that_wrapped_maps_forward() {
        // 36 valid bits: the counter wrapped between calibration and use.
        let top = (1u64 << 36) - 10;
        let c = cal(top, 1_000_000);
        assert_eq!(host_ns(5, &c, 1.0, 36), 1_000_015);
        assert_eq!(host_ns(top - 5, &c, 1.0, 36), 999_995);
    }

    #[test]
    fn identity_on_a_monotonic_device_clock() {
        // lavapipe: DEVICE is CLOCK_MONOTONIC in ns.
        let c = cal(123_456_789_000, 123_456_789_000);
        for t in [123_456_000_000u64, 123_456_789_000, 123_999_999_999] {
            assert_eq!(host_ns(t, &c, 1.0, 64), t);
        }
    }
}
