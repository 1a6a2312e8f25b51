//! What `--stats` derives from a frame's pipeline statistics: overdraw of
//! the G-buffer pass and the enhancement's compute invocations per pixel.

use serde::Serialize;
use serde_json::Value;

use super::settings::sample_layout;
use super::PassTiming;

/// Why a multisampled G-buffer has no overdraw figure.
pub const MULTISAMPLED_NOTE: &str = "the G-buffer is multisampled: its object ids cannot be read back, \
     so covered pixels (and overdraw) are not counted";

/// A frame's derived figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrameStatistics {
    /// G-buffer pixels where an object was drawn (id ≠ 0), counted on the
    /// read-back of the id target; `None` where it cannot be read back.
    pub covered_pixels: Option<u64>,
    /// G-buffer fragment-shader invocations ÷ covered pixels.
    pub overdraw: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub overdraw_note: Option<&'static str>,
    /// Compute invocations of the enhancement pass ÷ output pixels; `None`
    /// without an enhancement pass.
    pub enhance_invocations_per_pixel: Option<f64>,
    /// The same ÷ G-buffer pixels, where supersampling makes those more.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub enhance_invocations_per_gbuffer_pixel: Option<f64>,
}

/// Pixels where an object was drawn: id 0 is the background.
pub fn covered_pixels(ids: &[u32]) -> u64 {
    ids.iter().filter(|&&id| id != 0).count() as u64
}

impl FrameStatistics {
    /// From the passes of a frame at output size `extent` with `samples`
    /// per pixel, and its G-buffer ids where they were read back; `None`
    /// where the passes carry no statistics.
    pub fn derive(passes: &[PassTiming], ids: Option<&[u32]>, extent: [u32; 2], samples: u32) -> Option<Self> {
        let counted = |name| passes.iter().find(|p| p.name == name).and_then(|p| p.statistics);
        let gbuffer = counted("gbuffer")?;
        let (stride, per_pixel) = sample_layout(samples);
        let output_pixels = extent[0] as f64 * extent[1] as f64;
        let gbuffer_pixels = output_pixels * (stride * stride) as f64;
        let covered = ids.map(covered_pixels);
        let enhance = counted("enhance").map(|e| e.compute_invocations as f64);
        Some(Self {
            covered_pixels: covered,
            overdraw: covered.map(|c| gbuffer.fragment_invocations as f64 / c as f64),
            overdraw_note: (covered.is_none() && per_pixel > 1).then_some(MULTISAMPLED_NOTE),
            enhance_invocations_per_pixel: enhance.map(|e| e / output_pixels),
            enhance_invocations_per_gbuffer_pixel: enhance.filter(|_| stride > 1).map(|e| e / gbuffer_pixels),
        })
    }

    /// `render --timings --stats`: the counts per pass of `passes`, then
    /// the figures per pixel.
    pub fn table(&self, passes: &[PassTiming]) -> String {
        let mut out = format!(
            "{:<10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}\n",
            "pass", "ia verts", "ia prims", "vs inv", "clip inv", "clip prims", "fs inv", "cs inv"
        );
        for p in passes {
            if let Some(c) = &p.statistics {
                out += &format!(
                    "{:<10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}\n",
                    p.name,
                    c.input_vertices,
                    c.input_primitives,
                    c.vertex_invocations,
                    c.clipping_invocations,
                    c.clipping_primitives,
                    c.fragment_invocations,
                    c.compute_invocations
                );
            }
        }
        let figure = |v: Option<f64>| v.map_or("n/a".into(), |x| format!("{x:.3}"));
        let covered = self.covered_pixels.map_or("n/a".into(), |c| c.to_string());
        out += &format!("covered pixels {covered}, overdraw {}\n", figure(self.overdraw));
        if let Some(note) = self.overdraw_note {
            out += &format!("  ({note})\n");
        }
        out += &format!(
            "enhance invocations per pixel {}\n",
            figure(self.enhance_invocations_per_pixel)
        );
        if let Some(g) = self.enhance_invocations_per_gbuffer_pixel {
            out += &format!("  per G-buffer pixel {g:.3}\n");
        }
        out
    }

    pub fn to_json(&self) -> Value {
        serde_json::to_value(self).expect("plain numbers and strings")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::statistics::PipelineStatistics;

    fn pass(name: &'static str, fragment: u64, compute: u64) -> PassTiming {
        PassTiming {
            name,
            gpu_ms: None,
            dispatches: Vec::new(),
            statistics: Some(PipelineStatistics {
                fragment_invocations: fragment,
                compute_invocations: compute,
                ..Default::default()
            }),
        }
    }

    #[test]
    fn overdraw_and_invocations_per_pixel() {
        let passes = [pass("gbuffer", 30, 0), pass("enhance", 0, 64)];
        let ids = [0, 1, 2, 0, 3, 0];
        let s = FrameStatistics::derive(&passes, Some(&ids), [3, 2], 1).unwrap();
        assert_eq!(s.covered_pixels, Some(3));
        assert_eq!(s.overdraw, Some(10.0));
        assert_eq!(s.enhance_invocations_per_pixel, Some(64.0 / 6.0));
        assert_eq!(s.enhance_invocations_per_gbuffer_pixel, None);
        assert_eq!(s.overdraw_note, None);
    }

    #[test]
    fn supersampling_counts_gbuffer_pixels_and_msaa_has_a_note() {
        let passes = [pass("gbuffer", 30, 0), pass("enhance", 0, 54)];
        let s = FrameStatistics::derive(&passes, Some(&[1; 54]), [3, 2], 9).unwrap();
        assert_eq!(s.overdraw, Some(30.0 / 54.0));
        assert_eq!(s.enhance_invocations_per_pixel, Some(9.0));
        assert_eq!(s.enhance_invocations_per_gbuffer_pixel, Some(1.0));
        let m = FrameStatistics::derive(&passes, None, [3, 2], 4).unwrap();
        assert_eq!((m.covered_pixels, m.overdraw), (None, None));
        assert_eq!(m.overdraw_note, Some(MULTISAMPLED_NOTE));
        assert!(m.to_json()["overdraw"].is_null());
    }

    #[test]
    fn no_statistics_no_figures() {
        let mut p = pass("gbuffer", 1, 0);
        p.statistics = None;
        assert_eq!(FrameStatistics::derive(&[p], None, [1, 1], 1), None);
    }
}
