//! Which seeds a sweep trains: a count (`5`: seeds 0..5), a range
//! (`100-104`: 100 to 104) or a list (`0,3,7`). A range or list names seeds
//! that played no part in choosing a setting (fresh seeds for the report,
//! after tuning on 0..k).

/// A list of seeds as a command line gives it ([`parse_seeds`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Seeds(pub Vec<u64>);

impl std::str::FromStr for Seeds {
    type Err = String;
    fn from_str(text: &str) -> Result<Seeds, String> {
        parse_seeds(text).map(Seeds)
    }
}

/// Most seeds one plan may list.
pub const MAX_SEEDS: usize = 1000;

/// The seeds `text` names, in order, each once; the message says what is
/// allowed.
pub fn parse_seeds(text: &str) -> Result<Vec<u64>, String> {
    let bad = |why: &str| {
        format!(
            "--seeds {text}: {why} (a count like 5 for seeds 0..5, a range like 100-104, or a list like 0,3,7; at most {MAX_SEEDS} seeds)"
        )
    };
    let num = |s: &str| {
        s.trim()
            .parse::<u64>()
            .map_err(|_| bad("not a seed number"))
    };
    let t = text.trim();
    let seeds: Vec<u64> = if t.contains(',') {
        t.split(',').map(num).collect::<Result<_, _>>()?
    } else if let Some((a, b)) = t.split_once('-') {
        let (a, b) = (num(a)?, num(b)?);
        if a > b {
            return Err(bad("the range's first seed is above its last"));
        }
        if b - a >= MAX_SEEDS as u64 {
            return Err(bad("too many seeds"));
        }
        (a..=b).collect()
    } else {
        let n = num(t)?;
        if n == 0 || n > MAX_SEEDS as u64 {
            return Err(bad("a count of 1 or more"));
        }
        (0..n).collect()
    };
    let mut seen = std::collections::BTreeSet::new();
    if let Some(d) = seeds.iter().find(|s| !seen.insert(**s)) {
        return Err(bad(&format!("seed {d} is given twice")));
    }
    if seeds.len() > MAX_SEEDS {
        return Err(bad("too many seeds"));
    }
    Ok(seeds)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_ranges_and_lists_name_their_seeds() {
        assert_eq!(parse_seeds("3"), Ok(vec![0, 1, 2]));
        assert_eq!(parse_seeds("100-104"), Ok(vec![100, 101, 102, 103, 104]));
        assert_eq!(parse_seeds("7-7"), Ok(vec![7]));
        assert_eq!(parse_seeds("0,3,7"), Ok(vec![0, 3, 7]));
        assert_eq!(parse_seeds(" 5 , 1 "), Ok(vec![5, 1]));
        for (bad, says) in [
            ("0", "count"),
            ("4-2", "above"),
            ("1,x", "not a seed"),
            ("1,1", "twice"),
            ("0-5000", "too many"),
            ("", "not a seed"),
            ("-3", "not a seed"),
        ] {
            let e = parse_seeds(bad).unwrap_err();
            assert!(e.contains(says) && e.contains("--seeds"), "{bad}: {e}");
        }
    }
}
