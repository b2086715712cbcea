//! Which runs a process computes: a shard of the sweep, or all of it.

use serde::{Deserialize, Serialize};

/// The runs with `run % count == index - 1` (`index` from 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl std::str::FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let parse = |x: &str| x.trim().parse::<u64>().ok();
        match s.split_once('/').map(|(k, n)| (parse(k), parse(n))) {
            Some((Some(index), Some(count))) if (1..=count).contains(&index) => {
                Ok(Self { index, count })
            }
            _ => Err(format!("`{s}` is not K/N with 1 ≤ K ≤ N")),
        }
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The runs one process computes: all of them, or a shard's.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Share {
    offset: u64,
    stride: u64,
    pub len: u64,
}

impl Share {
    pub fn new(runs: u64, shard: Option<Shard>) -> Self {
        let (offset, stride) = shard.map_or((0, 1), |s| (s.index - 1, s.count));
        let len = runs.saturating_sub(offset).div_ceil(stride);
        Self {
            offset,
            stride,
            len,
        }
    }

    /// The run at position `p` of the share.
    pub fn run(&self, p: u64) -> u64 {
        self.offset + p * self.stride
    }
}
