//! Where a sweep table came from, in its first line: the scenario (name and a hash of the
//! resolved scenario), the grid, the shard and the number of combinations. `--merge` checks it,
//! so that a shard of another scenario or grid, or a missing shard, cannot slip into a table.

use super::{Grid, Shard};
use crate::scenario::Scenario;

/// The first line of a sweep table, after `# `.
const PREFIX: &str = "# skidpad sweep";

/// What a sweep table records of its origin.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Provenance {
    /// The scenario's name.
    pub scenario: String,
    /// FNV-1a hash of the resolved scenario as TOML (16 hex digits).
    pub hash: String,
    /// The `--vary` arguments, in order.
    pub grid: String,
    /// Which slice this table holds.
    pub shard: Shard,
    /// Combinations in the whole grid.
    pub total: usize,
    /// Where `--shard auto` found the shard (`slurm:ID-MIN/COUNT`, `k8s:INDEX/N`), if it did.
    pub shard_from: Option<String>,
}

/// FNV-1a, 64 bit: a fixed, portable hash (unlike std's, which may change between releases).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

impl Provenance {
    /// The provenance of `shard` of `grid` over `base`.
    pub fn new(base: &Scenario, grid: &Grid, shard: Shard) -> Self {
        let text = base.to_toml().unwrap_or_default();
        Self {
            scenario: base.name.clone(),
            hash: format!("{:016x}", fnv1a(text.as_bytes())),
            grid: grid
                .axes
                .iter()
                .map(|a| a.spec.as_str())
                .collect::<Vec<_>>()
                .join(" "),
            shard,
            total: grid.len(),
            shard_from: None,
        }
    }

    /// The same, recording where `--shard auto` resolved the shard from.
    pub fn with_shard_from(mut self, from: String) -> Self {
        self.shard_from = Some(from);
        self
    }

    /// The line: `# skidpad sweep scenario=… hash=… shard=K/N [shard_from=…] total=T grid=…`.
    pub fn line(&self) -> String {
        let from = self
            .shard_from
            .as_ref()
            .map_or(String::new(), |f| format!(" shard_from={f}"));
        format!(
            "{PREFIX} scenario={} hash={} shard={}{from} total={} grid={}",
            self.scenario, self.hash, self.shard, self.total, self.grid
        )
    }

    /// Reads a line written by [`Self::line`]; `None` if it is not one.
    pub fn parse(line: &str) -> Option<Self> {
        let rest = line.trim_end().strip_prefix(PREFIX)?.trim_start();
        let (head, grid) = rest.split_once(" grid=")?;
        let mut fields = std::collections::BTreeMap::new();
        for part in head.split(' ') {
            let (k, v) = part.split_once('=')?;
            fields.insert(k, v);
        }
        Some(Self {
            scenario: fields.get("scenario")?.to_string(),
            hash: fields.get("hash")?.to_string(),
            grid: grid.to_string(),
            shard: Shard::parse(fields.get("shard")?).ok()?,
            total: fields.get("total")?.parse().ok()?,
            shard_from: fields.get("shard_from").map(|f| f.to_string()),
        })
    }

    /// The same sweep as `other` (any shard of it).
    pub fn same_sweep(&self, other: &Self) -> Result<(), String> {
        let differ = |what: &str, a: &str, b: &str| Err(format!("its {what} is {a}, not {b}"));
        if self.hash != other.hash {
            return differ(
                "scenario",
                &format!("{} (hash {})", self.scenario, self.hash),
                &format!("{} (hash {})", other.scenario, other.hash),
            );
        }
        if self.grid != other.grid {
            return differ("grid", &self.grid, &other.grid);
        }
        if self.shard.n != other.shard.n {
            return differ(
                "shard count",
                &self.shard.n.to_string(),
                &other.shard.n.to_string(),
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::Vary;

    #[test]
    fn the_line_reads_back() {
        let s = crate::scenario::load("seed000_s1", &[]).unwrap();
        let grid = Grid::new(vec![Vary::parse("controller.omega_o=50:150:3").unwrap()]).unwrap();
        let p = Provenance::new(&s, &grid, Shard { k: 2, n: 4 });
        assert_eq!(Provenance::parse(&p.line()), Some(p.clone()));
        assert!(p.line().contains("grid=controller.omega_o=50:150:3"));
        let other = crate::scenario::load("seed000_s1", &["robot.mc=31".into()]).unwrap();
        assert!(
            Provenance::new(&other, &grid, Shard::ALL)
                .same_sweep(&p)
                .is_err()
        );
        assert_eq!(Provenance::parse("index,a"), None);
    }
}
