//! The text tables the CLI prints, laid out from their content: every column as wide as
//! its widest cell or head, counted in characters (not bytes: the cells hold ′ ° ± × ν),
//! so that a table reads aligned for any label length. A cell is one or more parts joined
//! by a space, each part aligned with the same part of the rows above and below (a value,
//! its interval, the paper's value beside it).
//!
//! Numbers are written by [`fixed`], [`signed`] and [`sig`] (angles), which never print a
//! signed zero.

/// A table: a head per column, then rows of cells (each cell its parts). The leading
/// label columns (the row's names: one unless [`Grid::labels`] says more) are
/// left-aligned, the others right-aligned, part by part.
#[derive(Debug, Clone, Default)]
pub struct Grid {
    heads: Vec<String>,
    rows: Vec<Vec<Vec<String>>>,
    labels: usize,
}

/// The display width of `s`: its characters (every character the tables use is one
/// column wide).
pub fn width(s: &str) -> usize {
    s.chars().count()
}

/// `s` right-aligned in `w` columns.
fn right(s: &str, w: usize) -> String {
    format!("{}{s}", " ".repeat(w.saturating_sub(width(s))))
}

/// `s` left-aligned in `w` columns.
fn left(s: &str, w: usize) -> String {
    format!("{s}{}", " ".repeat(w.saturating_sub(width(s))))
}

/// `s` centred in `w` columns (the odd space on the right).
fn centred(s: &str, w: usize) -> String {
    let pad = w.saturating_sub(width(s));
    format!("{}{s}{}", " ".repeat(pad / 2), " ".repeat(pad - pad / 2))
}

/// `v` with `decimals` decimals, without the sign of a value that rounds to zero
/// (`-0.0001` → `0.000`, never `-0.000`).
pub fn fixed(v: f64, decimals: usize) -> String {
    unsign_zero(format!("{v:.decimals$}"))
}

/// An angle `v` \[arcmin\] to `digits` significant digits: fixed-point from 0.001′ up,
/// `4.2e-5` below, `0` for zero and for what is below the round-off of an angle in
/// double precision (`f64::EPSILON` rad, 7.6e-13′); never a signed zero.
pub fn sig(v: f64, digits: usize) -> String {
    if v.abs() < crate::ARCMIN_PER_RAD * f64::EPSILON {
        return "0".into();
    }
    let mag = v.abs().log10().floor() as i64;
    if mag < -3 {
        return format!("{v:.*e}", digits.saturating_sub(1));
    }
    fixed(v, (digits as i64 - 1 - mag).max(0) as usize)
}

/// `v` with `decimals` decimals and its sign (`+1.5`, `-1.5`), a value that rounds to
/// zero without one (`0.0`).
pub fn signed(v: f64, decimals: usize) -> String {
    unsign_zero(format!("{v:+.decimals$}"))
}

/// `s` without its sign where every digit is zero.
fn unsign_zero(s: String) -> String {
    match s.strip_prefix(['-', '+']) {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

impl Grid {
    /// A table of these column heads.
    pub fn new<S: Into<String>>(heads: impl IntoIterator<Item = S>) -> Self {
        Grid {
            heads: heads.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
            labels: 1,
        }
    }

    /// The table with its first `n` columns label columns (left-aligned).
    pub fn labels(mut self, n: usize) -> Self {
        self.labels = n;
        self
    }

    /// Adds a row: a cell per column, each its parts (missing cells are empty).
    pub fn row(&mut self, cells: Vec<Vec<String>>) {
        self.rows.push(cells);
    }

    /// The widths of part `k` of each column, over the rows.
    fn part_widths(&self) -> Vec<Vec<usize>> {
        let mut w: Vec<Vec<usize>> = vec![Vec::new(); self.heads.len()];
        for row in &self.rows {
            for (col, cell) in w.iter_mut().zip(row) {
                if col.len() < cell.len() {
                    col.resize(cell.len(), 0);
                }
                for (cw, p) in col.iter_mut().zip(cell) {
                    *cw = (*cw).max(width(p));
                }
            }
        }
        w
    }

    /// The cell `parts` laid out in the part widths `w` (a part no row has takes no room).
    fn cell(parts: &[String], w: &[usize], label: bool) -> String {
        let laid: Vec<String> = w
            .iter()
            .enumerate()
            .filter(|&(_, &pw)| pw > 0)
            .map(|(k, &pw)| {
                let p = parts.get(k).map_or("", String::as_str);
                if label { left(p, pw) } else { right(p, pw) }
            })
            .collect();
        laid.join(" ")
    }

    /// The table as text: the heads, a rule, the rows; every line indented by two spaces
    /// and of the same width.
    pub fn render(&self) -> String {
        let parts = self.part_widths();
        let inner: Vec<usize> = parts
            .iter()
            .map(|w| {
                let used: Vec<_> = w.iter().filter(|&&x| x > 0).collect();
                used.iter().copied().sum::<usize>() + used.len().saturating_sub(1)
            })
            .collect();
        let cols: Vec<usize> = self
            .heads
            .iter()
            .zip(&inner)
            .map(|(h, &w)| w.max(width(h)))
            .collect();
        let line = |cells: Vec<String>| format!("  {}\n", cells.join(" | "));
        let mut out = line(
            self.heads
                .iter()
                .zip(&cols)
                .enumerate()
                .map(|(j, (h, &w))| {
                    if j < self.labels {
                        left(h, w)
                    } else {
                        centred(h, w)
                    }
                })
                .collect(),
        );
        out += &format!(
            "  {}\n",
            cols.iter()
                .map(|&w| "-".repeat(w))
                .collect::<Vec<_>>()
                .join("-+-")
        );
        let empty = Vec::new();
        for row in &self.rows {
            out += &line(
                parts
                    .iter()
                    .zip(&cols)
                    .enumerate()
                    .map(|(j, (w, &cw))| {
                        let label = j < self.labels;
                        let c = Self::cell(row.get(j).unwrap_or(&empty), w, label);
                        if label { left(&c, cw) } else { right(&c, cw) }
                    })
                    .collect(),
            );
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_signed_zero() {
        assert_eq!(fixed(-0.0001, 3), "0.000");
        assert_eq!(fixed(-0.0, 1), "0.0");
        assert_eq!(fixed(-0.02, 1), "0.0");
        assert_eq!(fixed(-0.06, 1), "-0.1");
        assert_eq!(signed(-0.04, 1), "0.0");
        assert_eq!(signed(0.04, 1), "0.0");
        assert_eq!(signed(2.0, 1), "+2.0");
        assert_eq!(signed(-2.0, 0), "-2");
        assert_eq!(sig(-1e-320, 2), "0");
        assert_eq!(sig(-4.24e-5, 2), "-4.2e-5");
        assert_eq!(sig(0.01236, 2), "0.012");
        assert_eq!(sig(19.2, 3), "19.2");
        assert_eq!(sig(-0.0, 3), "0");
    }

    #[test]
    fn parts_align_and_every_line_is_as_wide() {
        let mut g = Grid::new(["noise", "heading ψ"]);
        g.row(vec![
            vec!["a_very_long_case_name".into()],
            vec!["1.0′".into()],
        ]);
        g.row(vec![
            vec!["x".into()],
            vec!["+130.2 %".into(), "(14 of 100)".into(), "[+9.7 %]".into()],
        ]);
        let text = g.render();
        let widths: Vec<usize> = text.lines().map(width).collect();
        assert!(widths.iter().all(|&w| w == widths[0]), "{text}");
        // The first part of each row ends in the same column.
        let lines: Vec<&str> = text.lines().collect();
        let end = |l: &str, p: &str| width(&l[..l.find(p).unwrap() + p.len()]);
        assert_eq!(end(lines[2], "1.0′"), end(lines[3], "+130.2 %"), "{text}");
    }
}
