//! The gray ground input of the reference neural controller: readings of real e-pucks on a gray
//! floor, one table of 4205 per ground sensor, sampled uniformly each step.
//!
//! The tables are `sim-core/data/epuck-gray-ground-readings.csv`, embedded in the binary; their
//! provenance and MIT license notice are in `sim-core/data/README.md`. Each value is read as the
//! `f64` nearest to its decimal text (at most six significant digits), as a C++ array of `Real`
//! initialised from those literals holds it.
//!
//! The rule ([`ground_input`]): after RM1.1's ground processing, a value `<= 0.1` is 0 (black), a
//! value `>= 0.95` is 1 (white), anything else (gray) is `table[sensor][k]` with `k` drawn by
//! [`Rng::uniform_int`]`(0, 4205)` (ARGoS's integer range mapping), one draw per gray input per
//! step from the robot's controller stream, left, centre, right in that order.

use std::sync::LazyLock;

use crate::rng::Rng;

/// Readings per sensor in each table.
pub const GRAY_SAMPLES: usize = 4205;
/// The reference's mapping: a processed ground value at most this is black (input 0).
pub const GROUND_INPUT_BLACK: f64 = 0.1;
/// The reference's mapping: a processed ground value at least this is white (input 1).
pub const GROUND_INPUT_WHITE: f64 = 0.95;

/// The embedded CSV: header `index,left,center,right`, then 4205 rows.
pub const GRAY_READINGS_CSV: &str = include_str!("../../../data/epuck-gray-ground-readings.csv");

/// The three tables, indexed `[sensor][k]` (sensor 0 left, 1 centre, 2 right).
pub type GrayTables = [[f64; GRAY_SAMPLES]; 3];

/// The embedded tables, parsed once (the embedded text is checked by this module's tests, so the
/// parse cannot fail in a build that passed them).
static TABLES: LazyLock<Box<GrayTables>> = LazyLock::new(|| {
    parse_gray_tables(GRAY_READINGS_CSV)
        .unwrap_or_else(|e| panic!("embedded gray-ground table is malformed: {e}"))
});

/// The embedded tables of real gray readings.
pub fn gray_tables() -> &'static GrayTables {
    &TABLES
}

/// Parses the gray-readings CSV strictly: the header, then exactly [`GRAY_SAMPLES`] rows whose
/// index runs 0, 1, 2, ... and whose three readings are finite and in [0, 1]. The error names the
/// line and what is wrong.
pub fn parse_gray_tables(text: &str) -> Result<Box<GrayTables>, String> {
    let mut lines = text.lines();
    let header = lines.next().unwrap_or("");
    if header.trim_end() != "index,left,center,right" {
        return Err(format!(
            "line 1: expected the header `index,left,center,right`, found `{header}`"
        ));
    }
    let mut tables = Box::new([[0.0; GRAY_SAMPLES]; 3]);
    let mut rows = 0;
    for (i, line) in lines.enumerate() {
        let line_no = i + 2;
        let line = line.trim_end();
        if line.is_empty() {
            continue;
        }
        if rows == GRAY_SAMPLES {
            return Err(format!("line {line_no}: more than {GRAY_SAMPLES} readings"));
        }
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != 4 {
            return Err(format!(
                "line {line_no}: expected 4 fields (index,left,center,right), found {}",
                fields.len()
            ));
        }
        if fields[0].parse::<usize>() != Ok(rows) {
            return Err(format!(
                "line {line_no}: expected index {rows}, found `{}`",
                fields[0]
            ));
        }
        for (sensor, field) in fields[1..].iter().enumerate() {
            let v: f64 = field
                .parse()
                .map_err(|_| format!("line {line_no}: `{field}` is not a number"))?;
            if !(0.0..=1.0).contains(&v) {
                return Err(format!("line {line_no}: reading {v} is outside [0, 1]"));
            }
            tables[sensor][rows] = v;
        }
        rows += 1;
    }
    if rows != GRAY_SAMPLES {
        return Err(format!(
            "expected {GRAY_SAMPLES} readings per sensor, found {rows}"
        ));
    }
    Ok(tables)
}

/// The network input of ground sensor `sensor` (0 left, 1 centre, 2 right) for the processed
/// ground value `g`: 0, 1, or a drawn real gray reading (one draw from `rng`, only when gray).
#[inline]
pub fn ground_input(g: f64, sensor: usize, rng: &mut Rng) -> f64 {
    if g <= GROUND_INPUT_BLACK {
        0.0
    } else if g >= GROUND_INPUT_WHITE {
        1.0
    } else {
        gray_reading(sensor, rng)
    }
}

/// A real gray reading of ground sensor `sensor`, at an index drawn uniformly in 0..4205.
#[inline]
pub fn gray_reading(sensor: usize, rng: &mut Rng) -> f64 {
    let k = rng.uniform_int(0, GRAY_SAMPLES as u32) as usize;
    gray_tables()[sensor][k]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Stream;

    fn mean_sd(v: &[f64]) -> (f64, f64) {
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0);
        (m, var.sqrt())
    }

    #[test]
    fn embedded_tables_parse_with_the_documented_statistics() {
        let t = parse_gray_tables(GRAY_READINGS_CSV).unwrap();
        assert_eq!(t[0][0], 0.339228);
        assert_eq!(t[2][1], 0.899225);
        // Means and standard deviations stated with the data (shared README, 4 decimals).
        let expected = [(0.4074, 0.1836), (0.3415, 0.1187), (0.4232, 0.1792)];
        for (sensor, (m, sd)) in expected.iter().enumerate() {
            let (tm, tsd) = mean_sd(&t[sensor]);
            assert!((tm - m).abs() < 5e-5, "sensor {sensor}: mean {tm}");
            assert!((tsd - sd).abs() < 5e-5, "sensor {sensor}: sd {tsd}");
        }
        let max_centre = t[1].iter().copied().fold(0.0, f64::max);
        assert_eq!(max_centre, 0.937309);
        assert_eq!(gray_tables()[1], t[1]);
    }

    #[test]
    fn malformed_tables_are_refused_by_line() {
        let ok_rows: String = (0..GRAY_SAMPLES)
            .map(|i| format!("{i},0.5,0.4,0.3\n"))
            .collect();
        assert!(parse_gray_tables(&format!("index,left,center,right\n{ok_rows}")).is_ok());
        let cases = [
            ("left,center,right\n".to_string(), "line 1"),
            (
                "index,left,center,right\n0,0.5,0.4\n".to_string(),
                "4 fields",
            ),
            (
                "index,left,center,right\n1,0.5,0.4,0.3\n".to_string(),
                "expected index 0",
            ),
            (
                "index,left,center,right\n0,0.5,x,0.3\n".to_string(),
                "`x` is not a number",
            ),
            (
                "index,left,center,right\n0,0.5,1.5,0.3\n".to_string(),
                "outside [0, 1]",
            ),
            (
                "index,left,center,right\n0,0.5,NaN,0.3\n".to_string(),
                "outside [0, 1]",
            ),
            (
                "index,left,center,right\n0,0.5,0.4,0.3\n".to_string(),
                "found 1",
            ),
            (
                format!("index,left,center,right\n{ok_rows}4205,0.1,0.1,0.1\n"),
                "more than 4205",
            ),
        ];
        for (text, needle) in cases {
            let e = parse_gray_tables(&text).unwrap_err();
            assert!(e.contains(needle), "{e:?} should name {needle:?}");
        }
    }

    #[test]
    fn mapping_of_hand_made_values() {
        let mut rng = Rng::stream(3, Stream::Controller, 1);
        for (g, want) in [
            (0.0, 0.0),
            (0.05, 0.0),
            (0.1, 0.0),
            (0.95, 1.0),
            (0.99, 1.0),
            (1.0, 1.0),
        ] {
            for sensor in 0..3 {
                let mut untouched = rng.clone();
                assert_eq!(
                    ground_input(g, sensor, &mut rng),
                    want,
                    "{g}, sensor {sensor}"
                );
                assert_eq!(rng.next_u64(), untouched.next_u64(), "no draw off gray");
            }
        }
        // Gray: exactly the table entry of the index drawn by uniform_int(0, 4205).
        for (sensor, g) in [(0, 0.5), (1, 0.10001), (2, 0.949)] {
            let mut copy = rng.clone();
            let k = copy.uniform_int(0, GRAY_SAMPLES as u32) as usize;
            assert_eq!(ground_input(g, sensor, &mut rng), gray_tables()[sensor][k]);
            assert_eq!(rng.next_u64(), copy.next_u64(), "one draw per gray input");
        }
    }

    #[test]
    fn gray_inputs_follow_the_tables_distribution() {
        // 200 000 draws per sensor: mean and s.d. within 4 standard errors of the table's.
        let mut rng = Rng::stream(11, Stream::Controller, 4);
        let n = 200_000;
        for sensor in 0..3 {
            let draws: Vec<f64> = (0..n)
                .map(|_| ground_input(0.5, sensor, &mut rng))
                .collect();
            let (m, sd) = mean_sd(&draws);
            let (tm, tsd) = mean_sd(&gray_tables()[sensor]);
            let se = tsd / (n as f64).sqrt();
            assert!(
                (m - tm).abs() < 4.0 * se,
                "sensor {sensor}: mean {m} vs {tm}"
            );
            assert!(
                (sd - tsd).abs() < 0.002,
                "sensor {sensor}: sd {sd} vs {tsd}"
            );
        }
        let mut hit = [false; GRAY_SAMPLES];
        for _ in 0..200_000 {
            hit[rng.uniform_int(0, GRAY_SAMPLES as u32) as usize] = true;
        }
        assert!(hit.iter().all(|h| *h), "every index 0..4205 is drawn");
    }
}
