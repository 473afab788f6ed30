//! `--shard K/N`: the K-th of N deterministic slices of a grid, for running one sweep as many
//! batch jobs. Points are dealt round-robin (point i goes to shard i mod N + 1), so that each
//! shard gets a similar mix of cheap and expensive points of an ordered grid.

use std::fmt;
use std::str::FromStr;

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Shard {
    /// 1-based index of this shard.
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// Whether grid point `point` (0-based) belongs to this shard.
    pub fn contains(&self, point: usize) -> bool {
        point % self.count == self.index - 1
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = crate::Error;

    fn from_str(text: &str) -> crate::Result<Shard> {
        let usage = "expected K/N with 1 <= K <= N, e.g. 2/8 for the second of eight shards";
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| crate::error::input!("--shard {text:?}: no '/' ({usage})"))?;
        let parse = |s: &str| s.trim().parse::<usize>().ok();
        match (parse(k), parse(n)) {
            (Some(index), Some(count)) if index >= 1 && index <= count => {
                Ok(Shard { index, count })
            }
            (Some(_), Some(_)) => Err(crate::error::input!(
                "--shard {text:?} is out of range ({usage})"
            )),
            _ => Err(crate::error::input!(
                "--shard {text:?}: K and N must be whole numbers ({usage})"
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_grid() {
        let n = 3;
        for point in 0..20 {
            let owners = (1..=n)
                .filter(|&k| Shard { index: k, count: n }.contains(point))
                .count();
            assert_eq!(owners, 1, "point {point}");
        }
        assert_eq!(
            "2/3".parse::<Shard>().unwrap(),
            Shard { index: 2, count: 3 }
        );
        for bad in ["0/3", "4/3", "3", "a/b", "1/0", "-1/2"] {
            let e = bad.parse::<Shard>().unwrap_err().to_string();
            assert!(e.contains(bad), "{e}");
        }
    }
}
