//! Bench output. Every bench hands its results to one [`BenchReport`]: one
//! JSON object under `--json`, else text of lines and tables; then the CSV
//! of its main rows and its plot, where asked for.
//!
//! Tables, CSV and JSON come from one `Serialize` row type per table: the
//! printed table (its header the field names), the CSV (the csv crate) and
//! the JSON (serde_json) all follow the struct, so a column is named once.
//!
//! Non-finite numbers: `NaN`/`inf` in the CSV, `null` in the JSON and `-`
//! in the table.

use std::io::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::Value;

use super::chart::{self, Chart};

/// What one bench reports.
pub struct BenchReport<'a, J> {
    /// What `--json` prints: the run's settings and every table.
    pub json: J,
    /// What is printed without `--json`.
    pub text: Text,
    /// What `--csv` writes.
    pub csv: Option<Csv<'a>>,
    pub plot: Option<Plot<'a>>,
}

/// Rows as CSV with a header line, for the file `path`.
pub struct Csv<'a> {
    path: &'a Path,
    bytes: Vec<u8>,
}

impl<'a> Csv<'a> {
    /// The CSV of `rows`, where `path` asks for one.
    pub fn of<T: Serialize>(path: Option<&'a Path>, rows: &[T]) -> Result<Option<Self>> {
        let Some(path) = path else { return Ok(None) };
        let bytes = csv_bytes(rows).with_context(|| format!("writing {} as CSV", path.display()))?;
        Ok(Some(Self { path, bytes }))
    }
}

/// An SVG of charts in a grid of `columns`, each panel `panel` pixels.
pub struct Plot<'a> {
    pub path: &'a Path,
    pub charts: Vec<Chart>,
    pub columns: usize,
    pub panel: (u32, u32),
}

impl<J: Serialize> BenchReport<'_, J> {
    /// Prints the JSON (with `json`) or the text, then writes the CSV and
    /// the plot. A closed stdout is an error, not a panic.
    pub fn emit(self, json: bool) -> Result<()> {
        if json {
            print_json(&self.json)?;
        } else {
            write!(std::io::stdout().lock(), "{}", self.text.0).context("writing the report to stdout")?;
        }
        if let Some(c) = self.csv {
            crate::output::write_atomic(c.path, &c.bytes).with_context(|| format!("writing {}", c.path.display()))?;
        }
        if let Some(p) = self.plot {
            chart::save_svg(p.path, &p.charts, p.columns, p.panel)?;
        }
        Ok(())
    }
}

/// A report's text: lines and tables, in the order added.
#[derive(Default)]
pub struct Text(String);

impl Text {
    /// A line; `\n`s inside it make more (a blank line after, say).
    pub fn line(mut self, line: impl AsRef<str>) -> Self {
        self.0 += line.as_ref();
        self.0.push('\n');
        self
    }

    /// Text as it is, its lines ended already.
    pub fn block(mut self, text: &str) -> Self {
        self.0 += text;
        self
    }

    pub fn table<T: Serialize>(self, rows: &[T]) -> Result<Self> {
        Ok(self.block(&table(rows)?))
    }

    /// A table with a blank line between groups (see [`table_grouped`]).
    pub fn grouped<T: Serialize>(self, rows: &[T], same_group: impl Fn(&T, &T) -> bool) -> Result<Self> {
        Ok(self.block(&table_grouped(rows, same_group)?))
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }
}

/// Prints `report` as pretty JSON on stdout; a closed pipe is an error,
/// not a panic.
fn print_json<T: Serialize>(report: &T) -> Result<()> {
    let text = serde_json::to_string_pretty(report)?;
    writeln!(std::io::stdout().lock(), "{text}").context("writing the JSON report to stdout")
}

/// Reads rows that a report's [`Csv`] wrote: an error names the file and the
/// line; a file without rows is an error too.
pub fn read_csv<T: DeserializeOwned>(path: &Path) -> Result<Vec<T>> {
    let text = crate::confine::read_text(path, crate::confine::CSV_BYTES).map_err(|e| match e {
        crate::confine::TextError::Io(e) => anyhow::Error::new(e).context(format!("cannot read {}", path.display())),
        refused => anyhow::anyhow!("{}: {refused}", path.display()),
    })?;
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let mut rows = Vec::new();
    for (k, line) in reader.deserialize::<T>().enumerate() {
        rows.push(line.with_context(|| format!("{}: line {}", path.display(), k + 2))?);
    }
    if rows.is_empty() {
        anyhow::bail!("{}: no rows", path.display());
    }
    Ok(rows)
}

fn csv_bytes<T: Serialize>(rows: &[T]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    Ok(w.into_inner().map_err(|e| e.into_error())?)
}

/// An aligned table of `rows`: text left-aligned, numbers right-aligned
/// and floats to four significant digits.
pub fn table<T: Serialize>(rows: &[T]) -> Result<String> {
    table_grouped(rows, |_, _| true)
}

/// `table` with a blank line between consecutive rows for which
/// `same_group` is false.
pub fn table_grouped<T: Serialize>(rows: &[T], same_group: impl Fn(&T, &T) -> bool) -> Result<String> {
    let Some(first) = rows.first() else {
        return Ok(String::new());
    };
    let header = field_names(first)?;
    let mut cells: Vec<Vec<Cell>> = Vec::with_capacity(rows.len());
    for r in rows {
        let Value::Object(map) = serde_json::to_value(r)? else {
            anyhow::bail!("a report row is not a struct");
        };
        cells.push(header.iter().map(|h| Cell::of(map.get(h))).collect());
    }
    let widths: Vec<usize> = header
        .iter()
        .enumerate()
        .map(|(k, h)| {
            cells
                .iter()
                .map(|r| r[k].text.chars().count())
                .fold(h.chars().count(), usize::max)
        })
        .collect();
    // A column of numbers is right-aligned, its header too.
    let right: Vec<bool> = (0..header.len()).map(|k| cells.iter().all(|r| r[k].right)).collect();
    let line = |texts: Vec<&str>| {
        let mut s = texts
            .iter()
            .zip(&widths)
            .zip(&right)
            .map(|((t, &w), &r)| if r { format!("{t:>w$}") } else { format!("{t:<w$}") })
            .collect::<Vec<_>>()
            .join("  ");
        s.truncate(s.trim_end().len());
        s.push('\n');
        s
    };
    let mut out = line(header.iter().map(String::as_str).collect());
    for (k, r) in cells.iter().enumerate() {
        if k > 0 && !same_group(&rows[k - 1], &rows[k]) {
            out.push('\n');
        }
        out += &line(r.iter().map(|c| c.text.as_str()).collect());
    }
    Ok(out)
}

/// The field names of a row, in declaration order (which the CSV header
/// keeps and a JSON map does not).
fn field_names<T: Serialize>(row: &T) -> Result<Vec<String>> {
    let bytes = csv_bytes(std::slice::from_ref(row))?;
    let mut reader = csv::Reader::from_reader(bytes.as_slice());
    Ok(reader.headers()?.iter().map(String::from).collect())
}

struct Cell {
    text: String,
    right: bool,
}

impl Cell {
    fn of(v: Option<&Value>) -> Cell {
        match v {
            None | Some(Value::Null) => Cell {
                text: "-".into(),
                right: true,
            },
            Some(Value::Number(n)) => Cell {
                text: match (n.as_i64(), n.as_u64(), n.as_f64()) {
                    (Some(i), _, _) => i.to_string(),
                    (_, Some(u), _) => u.to_string(),
                    (_, _, Some(f)) => number(f),
                    _ => n.to_string(),
                },
                right: true,
            },
            Some(Value::String(s)) => Cell {
                text: s.clone(),
                right: false,
            },
            Some(other) => Cell {
                text: other.to_string(),
                right: false,
            },
        }
    }
}

/// Four significant digits, without exponents between 1e-4 and 1e9.
pub fn number(v: f64) -> String {
    if !v.is_finite() {
        return "-".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let magnitude = v.abs().log10().floor();
    if !(-4.0..9.0).contains(&magnitude) {
        return format!("{v:.3e}");
    }
    let decimals = (3.0 - magnitude).max(0.0) as usize;
    format!("{v:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Row {
        name: &'static str,
        count: u32,
        ms: f64,
        ok: bool,
    }

    fn rows() -> Vec<Row> {
        vec![
            Row {
                name: "first",
                count: 3,
                ms: 12.3456,
                ok: true,
            },
            Row {
                name: "second, quoted",
                count: 10,
                ms: f64::NAN,
                ok: false,
            },
        ]
    }

    #[test]
    fn table_has_the_field_names_in_order_and_aligns() {
        let t = table(&rows()).unwrap();
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines[0], "name            count     ms  ok");
        assert_eq!(lines[1], "first               3  12.35  true");
        assert_eq!(lines[2], "second, quoted     10      -  false");
        let g = table_grouped(&rows(), |a, b| a.ok == b.ok).unwrap();
        assert_eq!(g.lines().nth(2), Some(""));
        assert_eq!(table::<Row>(&[]).unwrap(), "");
    }

    #[test]
    fn csv_and_json_follow_the_same_fields() {
        let csv = String::from_utf8(csv_bytes(&rows()).unwrap()).unwrap();
        assert_eq!(
            csv,
            "name,count,ms,ok\nfirst,3,12.3456,true\n\"second, quoted\",10,NaN,false\n"
        );
        let v = serde_json::to_value(rows()).unwrap();
        assert_eq!(v[1]["ms"], Value::Null);
        assert_eq!(v[0]["count"], 3);
    }

    #[test]
    fn report_text_keeps_lines_and_tables_in_order() {
        let t = Text::default()
            .line("heading")
            .table(&rows()[..1])
            .unwrap()
            .line("\nafter a blank line")
            .block("as it is\n");
        assert_eq!(
            t.as_str(),
            "heading\nname   count     ms  ok\nfirst      3  12.35  true\n\nafter a blank line\nas it is\n"
        );
        let c = Csv::of(Some(Path::new("x.csv")), &rows()).unwrap().unwrap();
        assert_eq!(c.bytes, csv_bytes(&rows()).unwrap());
        assert!(Csv::of(None, &rows()).unwrap().is_none());
    }

    #[test]
    fn numbers_keep_four_digits() {
        assert_eq!(number(0.16612), "0.1661");
        assert_eq!(number(32.844), "32.84");
        assert_eq!(number(161.0), "161.0");
        assert_eq!(number(16_000_000.4), "16000000");
        assert_eq!(number(2.5e-7), "2.500e-7");
        assert_eq!(number(-1.5), "-1.500");
        assert_eq!(number(f64::INFINITY), "-");
    }
}
