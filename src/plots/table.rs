//! Reading `trace.csv` back: numeric columns as `f64` vectors, the text
//! columns (`link`, `part`, `state`) as codes into a small dictionary each.
//!
//! The file is read line by line and text values are stored once, so the
//! table costs about 8 bytes per numeric cell (a 120 s Test 3 at 1 ms:
//! ~50 MB) and never holds the file's text. For drawing, [`TraceTable::read_at_most`]
//! caps the rows, so that plotting a long run costs what plotting
//! [`PLOT_ROWS`] rows does.

use std::io::BufRead;
use std::path::Path;

use super::PlotError;

/// A trace loaded into columns.
#[derive(Debug, Clone, Default)]
pub struct TraceTable {
    names: Vec<String>,
    numeric: Vec<Vec<f64>>,
    /// Per text column: the distinct values, and each row's index into them.
    text: Vec<(Vec<String>, Vec<u32>)>,
    is_text: Vec<bool>,
}

use crate::output::columns as col;

/// A column a reader needs is not in the trace.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("the trace has no column \"{0}\"")]
pub struct MissingColumn(pub String);

impl From<MissingColumn> for String {
    fn from(e: MissingColumn) -> Self {
        e.to_string()
    }
}

/// The index of `field` among a text column's distinct `values`, added
/// when new.
fn code_of(values: &mut Vec<String>, field: &str) -> u32 {
    let k = values.iter().position(|v| v == field).unwrap_or_else(|| {
        values.push(field.to_string());
        values.len() - 1
    });
    k as u32
}

/// Whether `path` names a Parquet trace (by its extension).
fn is_parquet(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("parquet"))
}

/// The most rows the plots read ([`TraceTable::read_at_most`]): every row
/// of a run of up to 200 s at 1 ms, about 75 MB for the 46 columns of the
/// FANUC's trace.
pub const PLOT_ROWS: usize = 200_000;

impl TraceTable {
    /// Read a trace file: `trace.csv`, or a Parquet trace (a `.parquet`
    /// file name), to the same columns and values.
    pub fn read(path: &Path) -> Result<Self, PlotError> {
        let format = |reason| PlotError::Trace { path: path.to_path_buf(), reason };
        if is_parquet(path) {
            return crate::output::parquet::read(path).and_then(Self::from_columns).map_err(format);
        }
        let io = |source| PlotError::Read { path: path.to_path_buf(), source };
        let mut reader = std::io::BufReader::new(std::fs::File::open(path).map_err(io)?);
        let mut line = String::new();
        let mut table: Option<Self> = None;
        let mut row = 0;
        loop {
            line.clear();
            if reader.read_line(&mut line).map_err(io)? == 0 {
                break;
            }
            let text = line.trim_end_matches(['\n', '\r']);
            match table.as_mut() {
                None => table = Some(Self::with_header(text).map_err(format)?),
                Some(t) => {
                    row += 1;
                    t.push_row(row, text).map_err(format)?;
                }
            }
        }
        table.ok_or_else(|| "the file is empty".to_string()).and_then(Self::finish).map_err(format)
    }

    /// Read a trace file keeping at most `max_rows` rows (≥ 1): all of them
    /// when there are no more; otherwise the file's rows are cut into
    /// consecutive groups of `k = ⌈rows / max_rows⌉` and each group is
    /// represented by its row of smallest `d_min` (its first when every
    /// `d_min` is blank), so the closest approach survives exactly. Two
    /// passes over the file; memory is bounded by `max_rows`, not by the
    /// length of the run.
    ///
    /// A Parquet trace is read whole and then thinned the same way (its
    /// columns are compact; the thinning bounds what the plots draw).
    pub fn read_at_most(path: &Path, max_rows: usize) -> Result<Self, PlotError> {
        if is_parquet(path) {
            return Ok(Self::read(path)?.thinned(max_rows));
        }
        let io = |source| PlotError::Read { path: path.to_path_buf(), source };
        let format = |reason| PlotError::Trace { path: path.to_path_buf(), reason };
        let open = || std::fs::File::open(path).map(std::io::BufReader::new).map_err(io);
        // The lines after the header, by a byte scan rather than a parse (a
        // blank line counts too: the bound is from above).
        let mut reader = open()?;
        let (mut ends, mut last) = (0usize, b'\n');
        loop {
            let chunk = reader.fill_buf().map_err(io)?;
            let Some(&end) = chunk.last() else { break };
            ends += chunk.iter().filter(|&&b| b == b'\n').count();
            last = end;
            let n = chunk.len();
            reader.consume(n);
        }
        let rows = (ends + usize::from(last != b'\n')).saturating_sub(1);
        let group = rows.div_ceil(max_rows.max(1)).max(1);
        if group == 1 {
            return Self::read(path);
        }
        let mut reader = open()?;
        let mut line = String::new();
        let mut table: Option<Self> = None;
        let (mut best, mut best_d, mut best_row) = (String::new(), f64::INFINITY, 0usize);
        let (mut in_group, mut row) = (0usize, 0usize);
        let mut d_col = 0;
        loop {
            line.clear();
            let end = reader.read_line(&mut line).map_err(io)? == 0;
            let text = line.trim_end_matches(['\n', '\r']);
            let Some(t) = table.as_mut() else {
                let t = Self::with_header(text).map_err(format)?;
                d_col = t.index(col::D_MIN).unwrap_or(0);
                table = Some(t);
                continue;
            };
            if !end && !text.trim().is_empty() {
                row += 1;
                let d = text.split(',').nth(d_col).and_then(|f| f.parse::<f64>().ok()).unwrap_or(f64::NAN);
                if in_group == 0 || d < best_d {
                    best.clear();
                    best.push_str(text);
                    best_d = if d.is_nan() { f64::INFINITY } else { d };
                    best_row = row;
                }
                in_group += 1;
            }
            if in_group > 0 && (in_group == group || end) {
                t.push_row(best_row, &best).map_err(format)?;
                in_group = 0;
            }
            if end {
                break;
            }
        }
        table.ok_or_else(|| "the file is empty".to_string()).and_then(Self::finish).map_err(format)
    }

    /// The table of columns read from a Parquet trace (all of one length:
    /// [`crate::output::parquet::read`] checks).
    fn from_columns(columns: Vec<(String, crate::output::parquet::Column)>) -> Result<Self, String> {
        use crate::output::parquet::Column;
        let names: Vec<&str> = columns.iter().map(|(n, _)| n.as_str()).collect();
        let mut table = Self::with_header(&names.join(","))?;
        for (i, (name, column)) in columns.into_iter().enumerate() {
            match (column, table.is_text[i]) {
                (Column::Numeric(v), false) => table.numeric[i] = v,
                (Column::Text(v), true) => {
                    let (values, codes) = &mut table.text[i];
                    codes.extend(v.iter().map(|field| code_of(values, field)));
                }
                (Column::Numeric(_), true) => return Err(format!("column \"{name}\" should be text, not numbers")),
                (Column::Text(_), false) => return Err(format!("column \"{name}\" should be numbers, not text")),
            }
        }
        table.finish()
    }

    /// At most `max_rows` rows (≥ 1), chosen as [`TraceTable::read_at_most`]
    /// chooses them from a file: each group of `⌈rows / max_rows⌉`
    /// consecutive rows kept as its row of smallest `d_min`.
    fn thinned(self, max_rows: usize) -> Self {
        let group = self.len().div_ceil(max_rows.max(1)).max(1);
        if group == 1 {
            return self;
        }
        let d = self.index(col::D_MIN).filter(|&i| !self.is_text[i]).map(|i| &self.numeric[i]);
        let keep: Vec<usize> = (0..self.len())
            .step_by(group)
            .map(|start| {
                let end = (start + group).min(self.len());
                let Some(d) = d else { return start };
                // The first of the smallest; a NaN d_min never beats a number.
                (start..end).fold(start, |best, r| {
                    let (a, b) = (d[r], d[best]);
                    if !a.is_nan() && (b.is_nan() || a < b) { r } else { best }
                })
            })
            .collect();
        let mut out = self;
        for (i, text) in out.is_text.iter().enumerate() {
            if *text {
                let codes = &mut out.text[i].1;
                *codes = keep.iter().map(|&r| codes[r]).collect();
            } else {
                let values = &mut out.numeric[i];
                *values = keep.iter().map(|&r| values[r]).collect();
            }
        }
        out
    }

    /// Parse CSV text in the trace's format.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut lines = text.lines();
        let mut table = Self::with_header(lines.next().ok_or("the file is empty")?)?;
        for (row, line) in lines.enumerate() {
            table.push_row(row + 1, line)?;
        }
        table.finish()
    }

    fn with_header(header: &str) -> Result<Self, String> {
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        for required in [col::T, col::D_MIN, col::TCP_X, col::TCP_Y, col::HUMAN_X, col::HUMAN_Y, col::STATE] {
            if !names.iter().any(|n| n == required) {
                return Err(format!("not a safecell trace: no column \"{required}\""));
            }
        }
        let is_text: Vec<bool> = names.iter().map(|n| col::TEXT.contains(&n.as_str())).collect();
        Ok(Self {
            numeric: vec![Vec::new(); names.len()],
            text: vec![(Vec::new(), Vec::new()); names.len()],
            names,
            is_text,
        })
    }

    /// Add data row `row` (1-based; line `row + 1` of the file).
    fn push_row(&mut self, row: usize, line: &str) -> Result<(), String> {
        if line.trim().is_empty() {
            return Ok(());
        }
        let mut count = 0;
        for (i, field) in line.split(',').enumerate() {
            if i >= self.names.len() {
                return Err(format!("line {}: more fields than columns", row + 1));
            }
            if self.is_text[i] {
                let (values, codes) = &mut self.text[i];
                codes.push(code_of(values, field));
            } else if field.is_empty() {
                self.numeric[i].push(f64::NAN);
            } else {
                let v = field.parse::<f64>().map_err(|_| {
                    format!("line {}: column \"{}\": \"{field}\" is not a number", row + 1, self.names[i])
                })?;
                self.numeric[i].push(v);
            }
            count += 1;
        }
        if count != self.names.len() {
            return Err(format!("line {}: {count} fields, the header has {}", row + 1, self.names.len()));
        }
        Ok(())
    }

    fn finish(self) -> Result<Self, String> {
        if self.is_empty() {
            return Err("the trace has a header but no rows".into());
        }
        Ok(self)
    }

    fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The column names, in file order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// A numeric column.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.index(name).filter(|&i| !self.is_text[i]).map(|i| self.numeric[i].as_slice())
    }

    /// A numeric column that must be there.
    pub fn require(&self, name: &str) -> Result<&[f64], MissingColumn> {
        self.column(name).ok_or_else(|| MissingColumn(name.to_string()))
    }

    /// A text column that must be there.
    pub fn require_text(&self, name: &str) -> Result<Vec<&str>, MissingColumn> {
        self.text(name).ok_or_else(|| MissingColumn(name.to_string()))
    }

    /// A text column, one value per row.
    pub fn text(&self, name: &str) -> Option<Vec<&str>> {
        self.index(name).filter(|&i| self.is_text[i]).map(|i| {
            let (values, codes) = &self.text[i];
            codes.iter().map(|&c| values[c as usize].as_str()).collect()
        })
    }

    /// Rows.
    pub fn len(&self) -> usize {
        match self.is_text.first() {
            Some(true) => self.text[0].1.len(),
            Some(false) => self.numeric[0].len(),
            None => 0,
        }
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of joints (`q1..qn` columns).
    pub fn dof(&self) -> usize {
        (1..).take_while(|i| self.index(&col::q(*i)).is_some()).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_rejects() {
        let t = TraceTable::parse(
            "t,q1,d_min,tcp_x,tcp_y,human_x,human_y,state\n0,1,2,3,4,5,6,hold\n0.1,1,2,3,4,5,6,avoid\n",
        )
        .unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t.dof(), 1);
        assert_eq!(t.column("t").unwrap(), &[0.0, 0.1]);
        assert_eq!(t.text("state").unwrap()[1], "avoid");
        assert!(TraceTable::parse("a,b\n1,2\n").unwrap_err().contains("no column \"t\""));
        let bad = TraceTable::parse("t,d_min,tcp_x,tcp_y,human_x,human_y,state\n0,x,1,1,1,1,hold\n").unwrap_err();
        assert_eq!(bad, "line 2: column \"d_min\": \"x\" is not a number");
        let short = TraceTable::parse("t,d_min,tcp_x,tcp_y,human_x,human_y,state\n0,1,1,1,1,1,hold\n0,1\n");
        assert_eq!(short.unwrap_err(), "line 3: 2 fields, the header has 7");
        assert_eq!(
            TraceTable::parse("t,d_min,tcp_x,tcp_y,human_x,human_y,state\n").unwrap_err(),
            "the trace has a header but no rows"
        );
    }

    #[test]
    fn reading_a_file_equals_parsing_its_text() {
        let text = "t,q1,d_min,tcp_x,tcp_y,human_x,human_y,state\r\n0,1,2,3,4,5,6,hold\r\n0.1,1,,3,4,5,6,avoid\r\n";
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("trace.csv");
        std::fs::write(&path, text).unwrap();
        let read = TraceTable::read(&path).unwrap();
        let parsed = TraceTable::parse(text).unwrap();
        assert_eq!(read.len(), 2);
        assert_eq!(read.text("state"), parsed.text("state"));
        assert_eq!(read.text("state").unwrap(), ["hold", "avoid"]);
        assert_eq!(read.column("q1"), parsed.column("q1"));
        assert!(read.column("d_min").unwrap()[1].is_nan());
        std::fs::write(&path, "").unwrap();
        let empty = TraceTable::read(&path).unwrap_err().to_string();
        assert!(empty.contains("the file is empty"), "{empty}");
    }

    #[test]
    fn a_capped_read_keeps_each_group_s_closest_row() {
        let mut text = String::from("t,d_min,tcp_x,tcp_y,human_x,human_y,state\n");
        // 10 rows; d_min dips to 0.25 at row 7 (t = 0.6).
        for k in 0..10 {
            let d = if k == 6 { 0.25 } else { 1.0 + k as f64 };
            let d = if k == 1 { String::new() } else { d.to_string() };
            text.push_str(&format!("{},{d},0,0,0,0,{}\n", k as f64 / 10.0, if k < 5 { "hold" } else { "avoid" }));
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("trace.csv");
        std::fs::write(&path, &text).unwrap();
        // No cap in effect: the same as a plain read.
        let all = TraceTable::read_at_most(&path, 10).unwrap();
        assert_eq!(all.column("t"), TraceTable::read(&path).unwrap().column("t"));
        // Groups of 3 (⌈10 / 4⌉): rows 0–2, 3–5, 6–8, 9, each by its
        // smallest d_min; the blank d_min of row 1 never wins.
        let capped = TraceTable::read_at_most(&path, 4).unwrap();
        assert_eq!(capped.column("t").unwrap(), &[0.0, 0.3, 0.6, 0.9]);
        assert_eq!(capped.column("d_min").unwrap(), &[1.0, 4.0, 0.25, 10.0]);
        assert_eq!(capped.text("state").unwrap(), ["hold", "hold", "avoid", "avoid"]);
        let one = TraceTable::read_at_most(&path, 1).unwrap();
        assert_eq!(one.column("d_min").unwrap(), &[0.25]);
    }
}
