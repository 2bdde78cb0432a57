//! `START..END`, the argument of `--design-range` (`modules generate` and `experiment`): design
//! indices from 0, END excluded, START < END; and its check against the number of designs.

use std::ops::Range;

/// Parses `START..END`; the error quotes the text and says what is expected.
pub fn parse(text: &str) -> Result<Range<u32>, String> {
    let error = || {
        format!(
            "\"{text}\": expected START..END, two design indices with START < END, such as 0..5"
        )
    };
    let (a, b) = text.split_once("..").ok_or_else(error)?;
    let (a, b): (u32, u32) = (
        a.parse().map_err(|_| error())?,
        b.parse().map_err(|_| error())?,
    );
    if a >= b {
        return Err(error());
    }
    Ok(a..b)
}

/// Checks that `range` lies within designs `0..designs` of `owner` (such as `the plan`); `count`
/// says where the count comes from (such as `designs = 10`).
pub fn check_within(
    range: &Range<u32>,
    designs: u32,
    owner: &str,
    count: &str,
) -> Result<(), String> {
    if range.end > designs {
        return Err(format!(
            "--design-range {}..{}: {owner} has designs 0..{designs} ({count})",
            range.start, range.end
        ));
    }
    Ok(())
}
