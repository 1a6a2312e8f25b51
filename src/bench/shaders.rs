//! `projtex bench shaders`: what the shader build puts in the binary. Per
//! program its variants and SPIR-V bytes, the totals against the build's
//! limits (160 modules, 4 MiB), and the size of the running executable.

use std::path::PathBuf;

use anyhow::{Context, Result};
use serde::Serialize;

use crate::shaders;

use super::report::{BenchReport, Csv, Text};

/// At most this many modules and bytes of SPIR-V in all.
pub const MAX_MODULES: usize = 160;
pub const MAX_SPIRV_BYTES: usize = 4 << 20;
/// The release binary's goal, in bytes.
pub const MAX_BINARY_BYTES: u64 = 16_000_000;

#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also write the per-program table as CSV.
    #[arg(long, value_parser = crate::output::output_arg)]
    pub csv: Option<PathBuf>,
}

#[derive(Serialize)]
struct Row {
    program: &'static str,
    /// The define groups the variants combine.
    groups: String,
    variants: usize,
    spirv_bytes: usize,
}

#[derive(Serialize)]
struct Report {
    modules: usize,
    spirv_bytes: usize,
    max_modules: usize,
    max_spirv_bytes: usize,
    binary: String,
    binary_bytes: u64,
    max_binary_bytes: u64,
    rows: Vec<Row>,
}

pub fn run(args: &Args) -> Result<()> {
    let rows: Vec<Row> = shaders::programs()
        .iter()
        .map(|p| Row {
            program: p.name,
            groups: p.features.join(" "),
            variants: p.variants.len(),
            spirv_bytes: p.variants.iter().map(|(_, m)| m.len()).sum(),
        })
        .collect();
    let (modules, spirv_bytes) = shaders::totals();
    let exe = std::env::current_exe().context("finding the running executable")?;
    let binary_bytes = std::fs::metadata(&exe)
        .with_context(|| format!("reading the size of {}", exe.display()))?
        .len();
    let verdict = |ok: bool| if ok { "within" } else { "OVER" };
    let text = Text::default()
        .table(&rows)?
        .line(format!(
            "{modules} modules ({} the limit of {MAX_MODULES}), {spirv_bytes} bytes of SPIR-V ({} {MAX_SPIRV_BYTES})",
            verdict(modules <= MAX_MODULES),
            verdict(spirv_bytes <= MAX_SPIRV_BYTES),
        ))
        .line(format!(
            "{}: {binary_bytes} bytes ({} the goal of {MAX_BINARY_BYTES} for a release build)",
            exe.display(),
            verdict(binary_bytes <= MAX_BINARY_BYTES),
        ));
    BenchReport {
        csv: Csv::of(args.csv.as_deref(), &rows)?,
        json: Report {
            modules,
            spirv_bytes,
            max_modules: MAX_MODULES,
            max_spirv_bytes: MAX_SPIRV_BYTES,
            binary: exe.display().to_string(),
            binary_bytes,
            max_binary_bytes: MAX_BINARY_BYTES,
            rows,
        },
        text,
        plot: None,
    }
    .emit(args.json)
}
