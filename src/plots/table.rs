//! Reading `trace.csv` back: numeric columns as `f64` vectors, the text
//! columns (`link`, `part`, `state`) as strings.

use std::path::Path;

use super::PlotError;

/// A trace loaded into columns.
#[derive(Debug, Clone, Default)]
pub struct TraceTable {
    names: Vec<String>,
    numeric: Vec<Vec<f64>>,
    text: Vec<Vec<String>>,
    is_text: Vec<bool>,
}

const TEXT_COLUMNS: [&str; 3] = ["link", "part", "state"];

impl TraceTable {
    /// Read a trace file.
    pub fn read(path: &Path) -> Result<Self, PlotError> {
        let text =
            std::fs::read_to_string(path).map_err(|source| PlotError::Read { path: path.to_path_buf(), source })?;
        Self::parse(&text).map_err(|reason| PlotError::Trace { path: path.to_path_buf(), reason })
    }

    /// Parse CSV text in the trace's format.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut lines = text.lines();
        let header = lines.next().ok_or("the file is empty")?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        for required in ["t", "d_min", "tcp_x", "tcp_y", "human_x", "human_y", "state"] {
            if !names.iter().any(|n| n == required) {
                return Err(format!("not a safecell trace: no column \"{required}\""));
            }
        }
        let is_text: Vec<bool> = names.iter().map(|n| TEXT_COLUMNS.contains(&n.as_str())).collect();
        let mut numeric = vec![Vec::new(); names.len()];
        let mut strings = vec![Vec::new(); names.len()];
        for (row, line) in lines.enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let mut count = 0;
            for (i, field) in line.split(',').enumerate() {
                if i >= names.len() {
                    return Err(format!("line {}: more fields than columns", row + 2));
                }
                if is_text[i] {
                    strings[i].push(field.to_string());
                } else if field.is_empty() {
                    numeric[i].push(f64::NAN);
                } else {
                    let v = field.parse::<f64>().map_err(|_| {
                        format!("line {}: column \"{}\": \"{field}\" is not a number", row + 2, names[i])
                    })?;
                    numeric[i].push(v);
                }
                count += 1;
            }
            if count != names.len() {
                return Err(format!("line {}: {count} fields, the header has {}", row + 2, names.len()));
            }
        }
        if numeric[0].is_empty() {
            return Err("the trace has a header but no rows".into());
        }
        Ok(Self { names, numeric, text: strings, is_text })
    }

    fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// A numeric column.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.index(name).filter(|&i| !self.is_text[i]).map(|i| self.numeric[i].as_slice())
    }

    /// A text column.
    pub fn text(&self, name: &str) -> Option<&[String]> {
        self.index(name).filter(|&i| self.is_text[i]).map(|i| self.text[i].as_slice())
    }

    /// Rows.
    pub fn len(&self) -> usize {
        self.numeric.first().map_or(0, Vec::len)
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of joints (`q1..qn` columns).
    pub fn dof(&self) -> usize {
        (1..).take_while(|i| self.index(&format!("q{i}")).is_some()).count()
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
    }
}
