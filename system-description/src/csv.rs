//! CSV in the format fmpy reads and writes: a header line, `time` first, numbers after.

use crate::error::{Error, Result, read_text};
use std::path::Path;

/// A CSV file held column by column.
#[derive(Clone, Debug)]
pub struct Table {
    pub names: Vec<String>,
    pub columns: Vec<Vec<f64>>,
    /// The line (from 1) each row was read from, for messages.
    pub lines: Vec<usize>,
}

fn unquote(field: &str) -> String {
    let field = field.trim();
    if field.len() >= 2 && field.starts_with('"') && field.ends_with('"') {
        field[1..field.len() - 1].replace("\"\"", "\"")
    } else {
        field.to_string()
    }
}

/// Splits a line at commas outside double quotes, each field unquoted.
pub fn fields(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut current = String::new();
    let mut quoted = false;
    for character in line.chars() {
        match character {
            '"' => {
                quoted = !quoted;
                current.push(character);
            }
            ',' if !quoted => out.push(unquote(&std::mem::take(&mut current))),
            _ => current.push(character),
        }
    }
    out.push(unquote(&current));
    out
}

impl Table {
    /// A table of columns as a CSV file with a header line and no blank lines holds them.
    pub fn from_columns(names: Vec<String>, columns: Vec<Vec<f64>>) -> Table {
        let rows = columns.first().map_or(0, Vec::len);
        Table {
            names,
            columns,
            lines: (2..rows + 2).collect(),
        }
    }

    pub fn read(path: &Path) -> Result<Table> {
        Table::parse(&path.display().to_string(), &read_text(path)?)
    }

    pub fn parse(file: &str, text: &str) -> Result<Table> {
        let bad = |line: usize, column: usize, message: String| Error::Parse {
            file: file.into(),
            line,
            column,
            message,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
        let (_, header) = lines
            .next()
            .ok_or_else(|| bad(1, 1, "empty CSV file: expected a header line".into()))?;
        let names = fields(header);
        if names.first().map(String::as_str) != Some("time") {
            return Err(bad(
                1,
                1,
                format!("the first column must be \"time\", found \"{}\"", names[0]),
            ));
        }
        let mut columns = vec![Vec::new(); names.len()];
        let mut row_lines = Vec::new();
        let mut last_time: Option<(f64, usize)> = None;
        for (i, line) in lines {
            let values = fields(line);
            if values.len() != names.len() {
                return Err(bad(
                    i + 1,
                    1,
                    format!("{} fields, the header has {}", values.len(), names.len()),
                ));
            }
            for (c, value) in values.iter().enumerate() {
                let number = crate::values::number_text(value)
                    .ok_or_else(|| bad(i + 1, c + 1, format!("\"{value}\" is not a number")))?;
                columns[c].push(number);
            }
            let time = columns[0][columns[0].len() - 1];
            if let Some((previous, previous_line)) = last_time
                && time < previous
            {
                return Err(bad(
                    i + 1,
                    1,
                    format!("the time column must not decrease ({time} after {previous} on line {previous_line})"),
                ));
            }
            last_time = Some((time, i + 1));
            row_lines.push(i + 1);
        }
        Ok(Table {
            names,
            columns,
            lines: row_lines,
        })
    }

    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }
}

/// Writes a number so it reads back as the same `f64`: the shortest round-trip text, by
/// zmij (about half the cost of `{:?}`, docs/performance.md); `NaN`, `inf` and `-inf`
/// as Rust and Python write them. Below 1e-4 in the exponent form, as `{:?}` and
/// Python's `repr` do: zmij writes 1.5e-5 as `0.000015`, and pandas's default parser
/// drops digits after leading zeros.
pub fn write_real(out: &mut impl std::io::Write, value: f64) -> std::io::Result<()> {
    let mut buffer = zmij::Buffer::new();
    let text = buffer.format(value);
    let (sign, magnitude) = text.split_at(usize::from(text.starts_with('-')));
    match magnitude.strip_prefix("0.0000") {
        // 1e-5 <= |value| < 1e-4: the only decade zmij writes with leading zeros.
        Some(digits) => {
            let (first, rest) = digits.split_at(1);
            let point = if rest.is_empty() { "" } else { "." };
            write!(out, "{sign}{first}{point}{rest}e-5")
        }
        None => out.write_all(text.as_bytes()),
    }
}

/// Writes an Integer, or a Boolean as 0 or 1, by itoa.
pub fn write_integer(out: &mut impl std::io::Write, value: i32) -> std::io::Result<()> {
    out.write_all(itoa::Buffer::new().format(value).as_bytes())
}

/// Quotes a header field when CSV needs it.
pub fn header_field(name: &str) -> String {
    if name.contains([',', '"', ' ']) {
        format!("\"{}\"", name.replace('"', "\"\""))
    } else {
        name.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_fmpy_style_files() {
        let table = Table::parse("x.csv", "\"time\",\"u\",b\n0,1.5,true\n1,-2e-3,false\n").unwrap();
        assert_eq!(table.names, ["time", "u", "b"]);
        assert_eq!(table.column("u"), Some(&[1.5, -2e-3][..]));
        assert_eq!(table.column("b"), Some(&[1.0, 0.0][..]));
    }

    /// RFC 4180: a comma inside double quotes belongs to the field, a doubled quote is one
    /// quote; names written by `header_field` read back as they were.
    #[test]
    fn a_quoted_comma_stays_inside_its_field() {
        let table = Table::parse("x.csv", "time,\"a,b\",\"say \"\"hi\"\"\"\n0,1,2\n").unwrap();
        assert_eq!(table.names, ["time", "a,b", "say \"hi\""]);
        assert_eq!(table.column("a,b"), Some(&[1.0][..]));
        assert_eq!(table.column("say \"hi\""), Some(&[2.0][..]));
        assert_eq!(fields(" 1 , \",\" ,2"), ["1", ",", "2"]);
        // Only a field that opens and closes with a quote is quoted: a trailing one is text.
        assert_eq!(fields("time,5\""), ["time", "5\""]);
        for name in ["a,b", "x \"y\"", "plain", "p.theta"] {
            assert_eq!(fields(&format!("time,{}", header_field(name))), ["time", name]);
        }
        assert_eq!(
            (header_field("a,b"), header_field("p.theta")),
            ("\"a,b\"".into(), "p.theta".into())
        );
    }

    /// Blank lines and `#` comments are skipped, yet every row keeps the line it was read
    /// from; a time repeated (a step in an input: fmpy's way to write a discontinuity) is
    /// not a decrease.
    #[test]
    fn rows_keep_their_lines_past_comments_blank_lines_and_repeated_times() {
        let table = Table::parse("x.csv", "# a comment\ntime,u\n0,1\n\n1,2\n# a step at 1 s\n1,3\n").unwrap();
        assert_eq!(table.column("u"), Some(&[1.0, 2.0, 3.0][..]));
        assert_eq!(table.lines, [3, 5, 7]);
        // Columns written out as a file with a header and no blank lines: rows on 2, 3, 4.
        let columns = Table::from_columns(
            vec!["time".into(), "u".into()],
            vec![vec![0.0, 1.0, 1.0], vec![1.0, 2.0, 3.0]],
        );
        let written = Table::parse("y.csv", "time,u\n0,1\n1,2\n1,3\n").unwrap();
        assert_eq!(columns.lines, written.lines);
        assert_eq!(columns.columns, written.columns);
    }

    #[test]
    fn errors_carry_the_position() {
        let error = Table::parse("x.csv", "time,u\n0,1\n1,oops\n").unwrap_err().to_string();
        assert_eq!(error, "x.csv: \"oops\" is not a number (line 3, column 2)");
        let error = Table::parse("x.csv", "time,u\n0,1\n\n1\n").unwrap_err().to_string();
        assert_eq!(error, "x.csv: 1 fields, the header has 2 (line 4, column 1)");
        let error = Table::parse("x.csv", "t,u\n").unwrap_err().to_string();
        assert!(error.contains("the first column must be \"time\""), "{error}");
        let error = Table::parse("x.csv", "time,u\n0,1\n1,2\n0.5,3\n")
            .unwrap_err()
            .to_string();
        assert_eq!(
            error,
            "x.csv: the time column must not decrease (0.5 after 1 on line 3) (line 4, column 1)"
        );
    }

    /// The text of zmij and of the `{:?}` the writer used before parse to the same `f64`
    /// for every kind of double: seeded random bit patterns (subnormals, huge, tiny,
    /// negative), the special values and the integers around 2^53.
    #[test]
    fn the_new_text_reads_back_as_the_old_text_did() {
        let mut bits = 0x9e37_79b9_7f4a_7c15u64;
        let random = std::iter::repeat_with(move || {
            bits ^= bits << 13;
            bits ^= bits >> 7;
            bits ^= bits << 17;
            f64::from_bits(bits)
        });
        let special = [
            0.0,
            -0.0,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            1e16,
            1e15,
            9007199254740993.0,
            0.1,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        let decade = [1e-5, 1.5e-5, -2.25e-5, 9.999999999999999e-5, 1.2248316908055637e-5];
        for value in random.take(200_000).chain(special).chain(decade) {
            let mut new = Vec::new();
            write_real(&mut new, value).unwrap();
            let text = String::from_utf8(new).unwrap();
            assert!(
                !text.contains("0.0000"),
                "{text}: leading zeros, as neither {{:?}} nor repr write them"
            );
            let new: f64 = text.parse().unwrap();
            let old: f64 = format!("{value:?}").parse().unwrap();
            assert!(
                new.to_bits() == old.to_bits() || (new.is_nan() && old.is_nan()),
                "{value:?}"
            );
            assert!(
                new.to_bits() == value.to_bits() || (value.is_nan() && new.is_nan()),
                "{value:?}"
            );
        }
    }

    #[test]
    fn integers_are_written_as_integers() {
        for value in [0, 1, -1, i32::MAX, i32::MIN] {
            let mut out = Vec::new();
            write_integer(&mut out, value).unwrap();
            assert_eq!(String::from_utf8(out).unwrap(), value.to_string());
        }
    }

    #[test]
    fn reals_round_trip() {
        for value in [0.1 + 0.2, 1e-300, -123456.789, 5e-324] {
            let mut out = Vec::new();
            write_real(&mut out, value).unwrap();
            assert_eq!(String::from_utf8(out).unwrap().parse::<f64>().unwrap(), value);
        }
    }
}
