//! The trace as Apache Parquet (`output.trace_format = "parquet"`):
//! `trace.parquet`, the same columns as `trace.csv`, in the same order and
//! under the same names ([`super::columns`]), for pandas, polars, DuckDB,
//! Arrow and the like.
//!
//! Types: the text columns (`link`, `part`, `state`) are UTF-8 strings,
//! null where the CSV leaves the field blank (`part` of a depth-cloud
//! point); the counts ([`INTEGERS`]) are 64-bit integers; every other
//! column is a 64-bit float, null where the CSV leaves it blank (`object_*`
//! with no object, `obs_age` before the first observation) and NaN where
//! it writes `NaN`. Floats are stored as they are, so the values are the
//! CSV's bit for bit. Snappy-compressed, in row groups of [`ROW_GROUP`]
//! rows.

use std::path::Path;
use std::sync::Arc;

use parquet::basic::{Compression, Encoding, LogicalType, Repetition, Type as Physical};
use parquet::column::reader::{ColumnReader, ColumnReaderImpl};
use parquet::data_type::{ByteArray, ByteArrayType, DataType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::{ColumnPath, Type};

use super::OutputError;
use super::atomic::AtomicFile;
use super::columns as col;

/// Rows per row group: small enough that encoding keeps pace with the
/// run on the writer thread instead of piling up at its end.
pub const ROW_GROUP: usize = 8_192;

/// The integer columns: counts and indices.
pub const INTEGERS: [&str; 4] = [col::CYCLES, col::POINTS, col::SEEN, col::NEAREST];

/// What a column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// 64-bit floats, nullable.
    Float,
    /// 64-bit integers.
    Integer,
    /// UTF-8 text, nullable.
    Text,
}

/// The kind of the column `name`.
pub fn kind(name: &str) -> Kind {
    if col::TEXT.contains(&name) {
        Kind::Text
    } else if INTEGERS.contains(&name) {
        Kind::Integer
    } else {
        Kind::Float
    }
}

/// One value of a trace row, as the writer produces it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cell<'a> {
    /// A float (NaN and infinities included).
    Number(f64),
    /// No value (a blank CSV field, a null).
    Blank,
    /// A count.
    Integer(u64),
    /// Text; empty is no value.
    Text(&'a str),
}

#[derive(Debug)]
enum Buffer {
    Float { values: Vec<f64>, defined: Vec<i16> },
    Integer(Vec<i64>),
    Text { values: Vec<ByteArray>, defined: Vec<i16> },
}

/// Writes `trace.parquet` row group by row group.
pub struct ParquetTrace {
    writer: SerializedFileWriter<AtomicFile>,
    buffers: Vec<Buffer>,
    rows: usize,
    path: std::path::PathBuf,
    /// The text values seen so far (link, part and state names: a
    /// handful), so that a row's text costs no allocation.
    texts: Vec<ByteArray>,
}

impl std::fmt::Debug for ParquetTrace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParquetTrace").field("path", &self.path).field("rows", &self.rows).finish()
    }
}

fn failed(path: &Path, e: impl std::fmt::Display) -> OutputError {
    OutputError::Io { path: path.to_path_buf(), source: std::io::Error::other(format!("Parquet: {e}")) }
}

impl ParquetTrace {
    /// Start writing the columns `names` into `file`.
    pub fn create(file: AtomicFile, names: &[String]) -> Result<Self, OutputError> {
        let path = file.target().to_path_buf();
        let fields = names
            .iter()
            .map(|name| {
                let (physical, repetition) = match kind(name) {
                    Kind::Float => (Physical::DOUBLE, Repetition::OPTIONAL),
                    Kind::Integer => (Physical::INT64, Repetition::REQUIRED),
                    Kind::Text => (Physical::BYTE_ARRAY, Repetition::OPTIONAL),
                };
                let mut builder = Type::primitive_type_builder(name, physical).with_repetition(repetition);
                if kind(name) == Kind::Text {
                    builder = builder.with_logical_type(Some(LogicalType::String));
                }
                builder.build().map(Arc::new)
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| failed(&path, e))?;
        let schema = Type::group_type_builder("trace").with_fields(fields).build().map_err(|e| failed(&path, e))?;
        let mut properties = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_created_by(format!("safecell {}", env!("CARGO_PKG_VERSION")));
        // Floats byte-stream-split (each byte plane together, which Snappy
        // then compresses far better than whole doubles) and without a
        // dictionary (few float columns repeat).
        for name in names.iter().filter(|n| kind(n) == Kind::Float) {
            let path = ColumnPath::from(name.as_str());
            properties = properties
                .set_column_dictionary_enabled(path.clone(), false)
                .set_column_encoding(path, Encoding::BYTE_STREAM_SPLIT);
        }
        let properties = properties.build();
        let writer =
            SerializedFileWriter::new(file, Arc::new(schema), Arc::new(properties)).map_err(|e| failed(&path, e))?;
        let buffers = names
            .iter()
            .map(|name| match kind(name) {
                Kind::Float => Buffer::Float { values: Vec::new(), defined: Vec::new() },
                Kind::Integer => Buffer::Integer(Vec::new()),
                Kind::Text => Buffer::Text { values: Vec::new(), defined: Vec::new() },
            })
            .collect();
        Ok(Self { writer, buffers, rows: 0, path, texts: Vec::new() })
    }

    /// Add one row, its cells in column order (exactly one per column).
    pub fn push_row<'a>(&mut self, cells: impl IntoIterator<Item = Cell<'a>>) -> Result<(), OutputError> {
        let mut n = 0;
        for (buffer, cell) in self.buffers.iter_mut().zip(cells) {
            n += 1;
            match (buffer, cell) {
                (Buffer::Float { values, defined }, Cell::Number(x)) => {
                    values.push(x);
                    defined.push(1);
                }
                (Buffer::Float { defined, .. }, Cell::Blank) => defined.push(0),
                (Buffer::Integer(values), Cell::Integer(x)) => values.push(x as i64),
                (Buffer::Text { defined, .. }, Cell::Blank | Cell::Text("")) => defined.push(0),
                (Buffer::Text { values, defined }, Cell::Text(s)) => {
                    let known = self.texts.iter().find(|t| t.data() == s.as_bytes());
                    let text = match known {
                        Some(t) => t.clone(),
                        None => {
                            self.texts.push(ByteArray::from(s));
                            ByteArray::from(s)
                        }
                    };
                    values.push(text);
                    defined.push(1);
                }
                (_, cell) => {
                    return Err(failed(&self.path, format!("column {}: {cell:?} does not fit its type", n - 1)));
                }
            }
        }
        if n != self.buffers.len() {
            return Err(failed(&self.path, format!("a row of {n} cells for {} columns", self.buffers.len())));
        }
        self.rows += 1;
        if self.rows >= ROW_GROUP { self.flush() } else { Ok(()) }
    }

    /// Write the buffered rows as one row group.
    fn flush(&mut self) -> Result<(), OutputError> {
        if self.rows == 0 {
            return Ok(());
        }
        let path = self.path.clone();
        let e = |e: parquet::errors::ParquetError| failed(&path, e);
        let mut group = self.writer.next_row_group().map_err(e)?;
        for buffer in &mut self.buffers {
            let Some(mut column) = group.next_column().map_err(e)? else {
                return Err(failed(&path, "fewer columns in the schema than buffers"));
            };
            match buffer {
                Buffer::Float { values, defined } => {
                    column.typed::<DoubleType>().write_batch(values, Some(defined), None).map_err(e)?;
                    values.clear();
                    defined.clear();
                }
                Buffer::Integer(values) => {
                    column.typed::<Int64Type>().write_batch(values, None, None).map_err(e)?;
                    values.clear();
                }
                Buffer::Text { values, defined } => {
                    column.typed::<ByteArrayType>().write_batch(values, Some(defined), None).map_err(e)?;
                    values.clear();
                    defined.clear();
                }
            }
            column.close().map_err(e)?;
        }
        group.close().map_err(e)?;
        self.rows = 0;
        Ok(())
    }

    /// Write what is buffered and the footer; the file is complete but not
    /// yet published (see [`AtomicFile::commit`]).
    pub fn finish(mut self) -> Result<AtomicFile, OutputError> {
        self.flush()?;
        let path = self.path.clone();
        self.writer.into_inner().map_err(|e| failed(&path, e))
    }
}

/// A column read back from a Parquet trace.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// Floats and integers as f64 (null: NaN).
    Numeric(Vec<f64>),
    /// Text (null: empty).
    Text(Vec<String>),
}

/// Read every column of a Parquet trace: (name, values) in file order.
/// A float or integer column reads as f64 with null as NaN, a text column
/// with null as the empty string: what the CSV reader makes of a blank.
pub fn read(path: &Path) -> Result<Vec<(String, Column)>, String> {
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let reader = SerializedFileReader::new(file).map_err(|e| format!("not a Parquet file: {e}"))?;
    let schema = reader.metadata().file_metadata().schema_descr_ptr();
    let mut columns: Vec<(String, Column)> = schema
        .columns()
        .iter()
        .map(|c| {
            let name = c.name().to_string();
            let column = match c.physical_type() {
                Physical::BYTE_ARRAY => Ok(Column::Text(Vec::new())),
                Physical::DOUBLE | Physical::INT64 | Physical::INT32 | Physical::FLOAT => {
                    Ok(Column::Numeric(Vec::new()))
                }
                other => Err(format!("column \"{name}\": type {other} is not one a safecell trace uses")),
            }?;
            Ok((name, column))
        })
        .collect::<Result<_, String>>()?;
    let mut total = 0;
    for g in 0..reader.num_row_groups() {
        let group = reader.get_row_group(g).map_err(|e| e.to_string())?;
        let rows = group.metadata().num_rows() as usize;
        total += rows;
        for (i, (name, column)) in columns.iter_mut().enumerate() {
            let bad = |e: parquet::errors::ParquetError| format!("column \"{name}\": {e}");
            let optional = schema.column(i).max_def_level() > 0;
            match (group.get_column_reader(i).map_err(bad)?, &mut *column) {
                (ColumnReader::DoubleColumnReader(mut r), Column::Numeric(out)) => {
                    let (read, defined, values) = read_all(&mut r, rows, optional).map_err(bad)?;
                    spread(out, read, defined.as_deref(), values, f64::NAN);
                }
                (ColumnReader::FloatColumnReader(mut r), Column::Numeric(out)) => {
                    let (read, defined, values) = read_all(&mut r, rows, optional).map_err(bad)?;
                    spread(out, read, defined.as_deref(), values.into_iter().map(f64::from).collect(), f64::NAN);
                }
                (ColumnReader::Int64ColumnReader(mut r), Column::Numeric(out)) => {
                    let (read, defined, values) = read_all(&mut r, rows, optional).map_err(bad)?;
                    spread(out, read, defined.as_deref(), values.into_iter().map(|v| v as f64).collect(), f64::NAN);
                }
                (ColumnReader::Int32ColumnReader(mut r), Column::Numeric(out)) => {
                    let (read, defined, values) = read_all(&mut r, rows, optional).map_err(bad)?;
                    spread(out, read, defined.as_deref(), values.into_iter().map(f64::from).collect(), f64::NAN);
                }
                (ColumnReader::ByteArrayColumnReader(mut r), Column::Text(out)) => {
                    let (read, defined, values) = read_all(&mut r, rows, optional).map_err(bad)?;
                    let values = values
                        .into_iter()
                        .map(|v| String::from_utf8(v.data().to_vec()))
                        .collect::<Result<Vec<_>, _>>()
                        .map_err(|_| format!("column \"{name}\": text that is not UTF-8"))?;
                    spread(out, read, defined.as_deref(), values, String::new());
                }
                _ => return Err(format!("column \"{name}\": its type changed between row groups")),
            }
            let len = match column {
                Column::Numeric(v) => v.len(),
                Column::Text(v) => v.len(),
            };
            if len != total {
                return Err(format!("column \"{name}\" has {len} values where the row groups hold more"));
            }
        }
    }
    Ok(columns)
}

/// Every record of a column chunk of `rows` rows: (records read, the
/// definition levels when the column is `optional`, the values present).
#[allow(clippy::type_complexity)]
fn read_all<T: DataType>(
    reader: &mut ColumnReaderImpl<T>,
    rows: usize,
    optional: bool,
) -> Result<(usize, Option<Vec<i16>>, Vec<T::T>), parquet::errors::ParquetError> {
    let mut defined: Vec<i16> = Vec::with_capacity(if optional { rows } else { 0 });
    let mut values = Vec::with_capacity(rows);
    let mut total = 0;
    while total < rows {
        let levels = optional.then_some(&mut defined);
        let (read, _, _) = reader.read_records(rows - total, levels, None, &mut values)?;
        if read == 0 {
            break;
        }
        total += read;
    }
    Ok((total, optional.then_some(defined), values))
}

/// Append `read` rows to `out`: `values` in order where `defined` is 1
/// (every row when there are no levels), `null` elsewhere.
fn spread<T>(out: &mut Vec<T>, read: usize, defined: Option<&[i16]>, values: Vec<T>, null: T)
where
    T: Clone,
{
    match defined {
        None => out.extend(values),
        Some(levels) => {
            let mut values = values.into_iter();
            for level in levels.iter().take(read) {
                match (*level > 0).then(|| values.next()).flatten() {
                    Some(v) => out.push(v),
                    None => out.push(null.clone()),
                }
            }
        }
    }
}
