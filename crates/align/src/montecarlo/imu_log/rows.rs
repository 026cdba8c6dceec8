//! The rows of an IMU log, streamed: comments, blank and header lines skipped, the
//! delimiter found on the first data line, each row parsed into at most seven numbers
//! through the `csv` crate, every error naming its line (rules: docs/allan.md, "The
//! IMU-log reader").

use crate::error::{AlignError, Result};
use std::io::{self, BufRead, BufReader, Read};

/// Longest line accepted, bytes: a row of seven numbers is < 200; a longer line is no
/// IMU log, and would be buffered whole.
pub(super) const MAX_LINE_BYTES: usize = 64 * 1024;

/// Most columns a log has.
pub(super) const MAX_COLUMNS: usize = 7;

/// Longest echo of a bad line in an error message, bytes.
const ECHO_BYTES: usize = 80;

/// `s` cut to [`ECHO_BYTES`] at a character boundary, marked when cut.
fn echo(s: &str) -> String {
    crate::error::clip(s, ECHO_BYTES)
}

/// The line number of an error.
fn at(line: u64) -> String {
    format!("imu_log line {line}")
}

/// A line longer than [`MAX_LINE_BYTES`], and where.
#[derive(Debug)]
struct TooLong(u64);

impl std::fmt::Display for TooLong {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {} is longer than {MAX_LINE_BYTES} bytes", self.0)
    }
}

impl std::error::Error for TooLong {}

/// A reader that fails on a line longer than [`MAX_LINE_BYTES`] (counting lines to say
/// which), so that no buffer grows with the input.
struct LineLimit<R> {
    inner: R,
    newlines: u64,
    run: usize,
}

impl<R> LineLimit<R> {
    /// The current line may not be longer than [`MAX_LINE_BYTES`].
    fn check(&self) -> io::Result<()> {
        if self.run > MAX_LINE_BYTES {
            let e = TooLong(self.newlines + 1);
            return Err(io::Error::new(io::ErrorKind::InvalidData, e));
        }
        Ok(())
    }

    /// Line by line through `chunk`.
    fn scan(&mut self, mut chunk: &[u8]) -> io::Result<()> {
        while let Some(p) = chunk.iter().position(|&b| b == b'\n') {
            self.run += p;
            self.check()?;
            self.run = 0;
            self.newlines += 1;
            chunk = &chunk[p + 1..];
        }
        self.run += chunk.len();
        self.check()
    }
}

impl<R: Read> Read for LineLimit<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.read(buf)?;
        let chunk = &buf[..n];
        let newline = |&b: &u8| b == b'\n';
        match (
            chunk.iter().position(newline),
            chunk.iter().rposition(newline),
        ) {
            // The lines wholly inside a chunk no longer than a line may be are short
            // enough: only the one it continues is checked, and the newlines counted (a
            // vectorised count, not a scan line by line).
            (Some(first), Some(last)) if n <= MAX_LINE_BYTES => {
                self.run += first;
                self.check()?;
                self.newlines += chunk.iter().filter(|&b| newline(b)).count() as u64;
                self.run = n - last - 1;
            }
            _ => self.scan(chunk)?,
        }
        Ok(n)
    }
}

/// An I/O error met at (or after) `line`, as the error of that line.
fn io_error(e: &io::Error, line: u64) -> AlignError {
    match e.get_ref().and_then(|i| i.downcast_ref::<TooLong>()) {
        Some(TooLong(l)) => AlignError::invalid(
            at(*l),
            format!("a line of more than {MAX_LINE_BYTES} bytes"),
            "must be a row of 6 or 7 numbers (is this an IMU log?)",
        ),
        None => AlignError::invalid(at(line), format!("unreadable ({e})"), "must be readable"),
    }
}

/// The delimiter of a data line: the first of `,` and `;` it holds, else spaces and tabs.
fn delimiter(line: &str) -> u8 {
    [b',', b';']
        .into_iter()
        .find(|&d| line.as_bytes().contains(&d))
        .unwrap_or(b' ')
}

/// The fields of a record, trimmed, into `out` (the first [`MAX_COLUMNS`]): their count
/// and whether all are blank. With spaces and tabs as delimiters, runs of them are one.
fn split_fields<'r>(
    rec: &'r csv::StringRecord,
    delim: u8,
    out: &mut [&'r str; MAX_COLUMNS],
) -> (usize, bool) {
    let (mut count, mut blank) = (0, true);
    let mut push = |f: &'r str| {
        let f = f.trim_ascii();
        if delim == b' ' && f.is_empty() {
            return;
        }
        if count < MAX_COLUMNS {
            out[count] = f;
        }
        blank &= f.is_empty();
        count += 1;
    };
    if delim == b' ' {
        rec.iter().flat_map(|f| f.split('\t')).for_each(&mut push);
    } else {
        rec.iter().for_each(&mut push);
    }
    (count, blank)
}

/// Reads lines until the first data line (comments, blank lines and headers, whose first
/// field is not a number, are skipped): that line, its number and its delimiter; `None`
/// for a log without one.
fn first_data_line(r: &mut impl BufRead) -> Result<Option<(Vec<u8>, u64, u8)>> {
    let mut buf = Vec::new();
    let mut line = 0;
    loop {
        buf.clear();
        if r.read_until(b'\n', &mut buf)
            .map_err(|e| io_error(&e, line + 1))?
            == 0
        {
            return Ok(None);
        }
        line += 1;
        let text = String::from_utf8_lossy(&buf);
        let t = text.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let d = delimiter(t);
        let first = if d == b' ' {
            t.split([' ', '\t']).find(|f| !f.is_empty())
        } else {
            t.split(char::from(d)).next().map(str::trim)
        };
        if first.is_some_and(|f| f.parse::<f64>().is_ok()) {
            return Ok(Some((buf, line, d)));
        }
    }
}

/// The data rows of a log, one at a time.
pub(super) struct Rows<'a> {
    csv: csv::Reader<Box<dyn Read + 'a>>,
    rec: csv::StringRecord,
    delim: u8,
    /// Line number of the csv reader's line 1.
    base: u64,
    /// Line of the last record read.
    line: u64,
}

impl<'a> Rows<'a> {
    /// The rows of `r` (lines before the first data line skipped).
    pub(super) fn new(r: impl Read + 'a) -> Result<Option<Self>> {
        let limited = LineLimit {
            inner: r,
            newlines: 0,
            run: 0,
        };
        let mut buffered = BufReader::with_capacity(MAX_LINE_BYTES, limited);
        let Some((first, line, delim)) = first_data_line(&mut buffered)? else {
            return Ok(None);
        };
        // The first data line again, then the rest, then a newline: every record ends in
        // one, so the reader's line count after a record is the line after it.
        let input: Box<dyn Read + 'a> = Box::new(
            io::Cursor::new(first)
                .chain(buffered)
                .chain(io::Cursor::new(b"\n")),
        );
        let csv = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .quoting(false)
            .comment(Some(b'#'))
            .delimiter(delim)
            .terminator(csv::Terminator::Any(b'\n'))
            .from_reader(input);
        Ok(Some(Rows {
            csv,
            rec: csv::StringRecord::new(),
            delim,
            base: line - 1,
            line,
        }))
    }

    /// The next data row into `out`: its number of columns (> [`MAX_COLUMNS`] values are
    /// not parsed) and its line; `None` at the end. Blank and comment lines are skipped.
    pub(super) fn next(&mut self, out: &mut [f64; MAX_COLUMNS]) -> Result<Option<(usize, u64)>> {
        loop {
            let read = self.csv.read_record(&mut self.rec);
            // Every record ends in a newline (`new`): the reader is on the line after it.
            let line = self.base + self.csv.position().line().saturating_sub(1);
            let more = read.map_err(|e| match e.kind() {
                csv::ErrorKind::Io(io) => io_error(io, self.line + 1),
                csv::ErrorKind::Utf8 { err, .. } => AlignError::invalid(
                    at(line),
                    format!("bytes that are not UTF-8 in field {}", err.field() + 1),
                    "must be numbers",
                ),
                _ => AlignError::invalid(at(self.line + 1), e, "must be CSV"),
            })?;
            if !more {
                return Ok(None);
            }
            self.line = line;
            if let Some(n) = self.parse(out)? {
                return Ok(Some((n, self.line)));
            }
        }
    }

    /// The current record's values; `None` for a blank or comment line.
    fn parse(&self, out: &mut [f64; MAX_COLUMNS]) -> Result<Option<usize>> {
        let (rec, d, line) = (&self.rec, self.delim, self.line);
        let whole = || {
            let joined: Vec<&str> = rec.iter().collect();
            echo(&joined.join(char::from(d).encode_utf8(&mut [0; 4])))
        };
        let mut fields: [&str; MAX_COLUMNS] = [""; MAX_COLUMNS];
        let (count, blank) = split_fields(rec, d, &mut fields);
        if count == 0 || blank {
            return if count <= 1 || d == b' ' {
                Ok(None)
            } else {
                Err(AlignError::invalid(at(line), whole(), "must be numbers"))
            };
        }
        if fields[0].starts_with('#') {
            return Ok(None);
        }
        for (k, f) in fields.iter().take(count).enumerate() {
            out[k] = match f.parse::<f64>() {
                Ok(v) if v.is_finite() => v,
                Ok(_) => return Err(AlignError::invalid(at(line), whole(), "must be finite")),
                Err(_) if k == 0 => {
                    return Err(AlignError::invalid(at(line), whole(), "must be numbers"));
                }
                Err(_) => {
                    return Err(AlignError::invalid(
                        at(line),
                        if f.is_empty() {
                            "(blank)".into()
                        } else {
                            echo(f)
                        },
                        format!("must be a number (column {} of {count})", k + 1),
                    ));
                }
            };
        }
        Ok(Some(count))
    }
}
