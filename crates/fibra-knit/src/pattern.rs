//! Stitch patterns: which stitches are knit and which purl, as seen from the fabric's front.
//!
//! A pattern is a grid of cells repeated over the panel, row 0 at the bottom, column 0 at the
//! panel's start of the course. The built-ins are the textbook fabrics (e.g. Spencer,
//! "Knitting Technology", 3rd ed., ch. 6): stockinette (all knit), reverse stockinette (all
//! purl), garter (knit and purl rows alternate), 1×1 and 2×2 rib (columns alternate), seed
//! (a checkerboard). A user pattern is a text grid of `k` and `p`, one line per row, top line
//! first as a chart is drawn, so the last line is row 0; blank lines and `#` comments skipped.

use std::fmt;
use std::str::FromStr;

/// A stitch as seen from the front.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stitch {
    Knit,
    Purl,
}

impl Stitch {
    /// +1 for knit, −1 for purl: the side the loop's legs lie on (+ = front).
    pub fn sign(self) -> f64 {
        match self {
            Stitch::Knit => 1.0,
            Stitch::Purl => -1.0,
        }
    }
}

/// A repeated grid of stitches.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pattern {
    /// A name for listings (`stockinette`, …, or `custom`).
    pub name: String,
    /// `cells[row][column]`, row 0 at the bottom; every row equally long.
    pub cells: Vec<Vec<Stitch>>,
}

/// The built-in pattern names.
pub const BUILT_IN: [&str; 6] = [
    "stockinette",
    "reverse",
    "garter",
    "rib1x1",
    "rib2x2",
    "seed",
];

impl Pattern {
    /// A built-in pattern by name (also `reverse-stockinette`, `rib`, `1x1`, `2x2`, `moss`).
    pub fn built_in(name: &str) -> Option<Pattern> {
        use Stitch::{Knit as K, Purl as P};
        let (n, cells) = match name.to_ascii_lowercase().as_str() {
            "stockinette" | "stocking" | "jersey" => ("stockinette", vec![vec![K]]),
            "reverse" | "reverse-stockinette" => ("reverse", vec![vec![P]]),
            "garter" => ("garter", vec![vec![K], vec![P]]),
            "rib1x1" | "rib" | "1x1" => ("rib1x1", vec![vec![K, P]]),
            "rib2x2" | "2x2" => ("rib2x2", vec![vec![K, K, P, P]]),
            "seed" | "moss" => ("seed", vec![vec![K, P], vec![P, K]]),
            _ => return None,
        };
        Some(Pattern {
            name: n.into(),
            cells,
        })
    }

    /// The stitch at column `c`, row `k` (any integers: the grid repeats).
    pub fn at(&self, c: i64, k: i64) -> Stitch {
        let row = &self.cells[k.rem_euclid(self.cells.len() as i64) as usize];
        row[c.rem_euclid(row.len() as i64) as usize]
    }

    /// The repeat's size: (columns, rows).
    pub fn repeat(&self) -> (usize, usize) {
        (self.cells[0].len(), self.cells.len())
    }
}

impl fmt::Display for Pattern {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (c, r) = self.repeat();
        write!(f, "{} ({c}×{r} repeat)", self.name)
    }
}

/// A chart: lines of one-character cells (spaces ignored, `#` comments and blank lines
/// skipped), every row as long as the first, at most 1024 × 1024, the top line the top row;
/// returned with row 0 at the bottom. `cell` reads one character.
pub fn parse_chart<T>(
    text: &str,
    what: &str,
    cell: impl Fn(char) -> Result<T, String>,
) -> Result<Vec<Vec<T>>, String> {
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("");
        let row = line
            .chars()
            .filter(|c| !c.is_whitespace())
            .map(|c| cell(c).map_err(|e| format!("line {}: {e}", i + 1)))
            .collect::<Result<Vec<_>, _>>()?;
        if !row.is_empty() {
            rows.push(row);
        }
    }
    if rows.is_empty() {
        return Err(format!("the {what} has no cells"));
    }
    let w = rows[0].len();
    if let Some(bad) = rows.iter().position(|r| r.len() != w) {
        return Err(format!(
            "the {what}'s rows differ in length: row {} has {} cells, the first {w}",
            bad + 1,
            rows[bad].len()
        ));
    }
    if rows.len() > 1024 || w > 1024 {
        return Err(format!("a {what} is at most 1024 × 1024 cells"));
    }
    rows.reverse();
    Ok(rows)
}

impl FromStr for Pattern {
    type Err = String;
    /// A user grid: lines of `k`/`p` (spaces ignored), top line = top row.
    fn from_str(text: &str) -> Result<Pattern, String> {
        let cells = parse_chart(text, "pattern", |c| match c.to_ascii_lowercase() {
            'k' => Ok(Stitch::Knit),
            'p' => Ok(Stitch::Purl),
            other => Err(format!(
                "`{other}` is not a stitch (use k for knit, p for purl)"
            )),
        })?;
        Ok(Pattern {
            name: "custom".into(),
            cells,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_ins_and_user_grids() {
        let g = Pattern::built_in("garter").unwrap();
        assert_eq!(g.at(5, 0), Stitch::Knit);
        assert_eq!(g.at(5, 1), Stitch::Purl);
        assert_eq!(g.at(5, -1), Stitch::Purl);
        let r = Pattern::built_in("rib2x2").unwrap();
        let row: Vec<_> = (0..8).map(|c| r.at(c, 3)).collect();
        use Stitch::{Knit as K, Purl as P};
        assert_eq!(row, [K, K, P, P, K, K, P, P]);
        let s = Pattern::built_in("seed").unwrap();
        assert_ne!(s.at(0, 0), s.at(1, 0));
        assert_ne!(s.at(0, 0), s.at(0, 1));
        for n in BUILT_IN {
            assert_eq!(Pattern::built_in(n).unwrap().name, n);
        }
        // The top line is the top row.
        let u: Pattern = "ppk\nkkk # bottom\n".parse().unwrap();
        assert_eq!(u.at(0, 0), K);
        assert_eq!(u.at(0, 1), P);
        assert_eq!(u.at(2, 1), K);
        assert_eq!(u.repeat(), (3, 2));
        assert!("kx".parse::<Pattern>().unwrap_err().contains("`x`"));
        assert!("kk\nk".parse::<Pattern>().unwrap_err().contains("differ"));
        assert!("\n#\n".parse::<Pattern>().is_err());
    }
}
