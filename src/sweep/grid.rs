//! The grid of a sweep: `--vary` axes (ranges or lists), their combinations, and shards.

use std::fmt;

/// One varied key: `count` values from `start` to `stop` (ends included) evenly or
/// geometrically spaced, or a list of values.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// Dotted scenario key, e.g. `terrain.mu`.
    pub key: String,
    /// Values in order.
    pub values: Vec<f64>,
    /// The argument as given, `key=start:stop:count[:log]` or `key=v1,v2,…`.
    pub spec: String,
}

/// The forms `--vary` takes, for messages.
pub const VARY_FORMS: &str = "KEY=START:STOP:COUNT (evenly spaced), KEY=START:STOP:COUNT:log \
     (geometric) or KEY=V1,V2,… (these values), e.g. terrain.mu=0.05:1.5:30, \
     controller.omega_o=1:1000:7:log, terrain.mu=0.1,0.5,1";

impl Vary {
    /// Parses `key=start:stop:count`, `key=start:stop:count:log` or `key=v1,v2,…` (the forms
    /// of `tune --param` and `--over`); the message names the argument and the forms.
    pub fn parse(arg: &str) -> Result<Self, String> {
        let err = |why: &str| format!("--vary {arg:?}: {why}; expected {VARY_FORMS}");
        let (key, range) = arg.split_once('=').ok_or_else(|| err("no '='"))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(err("the key is empty"));
        }
        let number = |s: &str, what: &str| {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| err(&format!("{what} {s:?} is not a finite number")))
        };
        let values = if range.contains(':') {
            let parts: Vec<&str> = range.split(':').map(str::trim).collect();
            let (start, stop, count, log) = match parts[..] {
                [start, stop, count] => (start, stop, count, false),
                [start, stop, count, "log"] => (start, stop, count, true),
                [_, _, _, other] => return Err(err(&format!("{other:?} is not \"log\""))),
                _ => {
                    return Err(err(
                        "a range needs three parts, and :log for a geometric one",
                    ));
                }
            };
            let (start, stop) = (number(start, "start")?, number(stop, "stop")?);
            let count: usize = count
                .parse()
                .ok()
                .filter(|c| (1..=100_000).contains(c))
                .ok_or_else(|| err("count must be a whole number from 1 to 100000"))?;
            if log && (start <= 0.0 || stop <= 0.0) {
                return Err(err("a geometric range needs start > 0 and stop > 0"));
            }
            spaced(start, stop, count, log)
        } else {
            let values = range
                .split(',')
                .enumerate()
                .map(|(i, v)| number(v, &format!("value {}", i + 1)))
                .collect::<Result<Vec<f64>, String>>()?;
            if values.len() > 100_000 {
                return Err(err("at most 100000 values"));
            }
            values
        };
        Ok(Self {
            key: key.to_string(),
            values,
            spec: format!("{key}={}", range.trim()),
        })
    }
}

/// `count` values from `start` to `stop`, ends exact, evenly or (`log`) geometrically spaced.
fn spaced(start: f64, stop: f64, count: usize, log: bool) -> Vec<f64> {
    (0..count)
        .map(|i| {
            if count == 1 || i == 0 {
                return start;
            }
            if i + 1 == count {
                return stop;
            }
            let y = i as f64 / (count - 1) as f64;
            tidy(if log {
                crate::math::exp(
                    crate::math::ln(start) + (crate::math::ln(stop) - crate::math::ln(start)) * y,
                )
            } else {
                start + (stop - start) * y
            })
        })
        .collect()
}

/// The value a person would write: rounded to 12 significant digits, so that 0.3 + 3 × 0.05 is
/// 0.45 and not 0.44999999999999996 (in the table and in the override alike).
fn tidy(v: f64) -> f64 {
    format!("{v:.11e}").parse().unwrap_or(v)
}

/// The position on each axis of combination `index` of a product of axes with `sizes` values,
/// the last axis varying fastest.
pub fn positions(index: usize, sizes: &[usize]) -> Vec<usize> {
    let mut rest = index;
    let mut out = vec![0; sizes.len()];
    for (slot, &n) in out.iter_mut().zip(sizes).rev() {
        *slot = rest % n;
        rest /= n;
    }
    out
}

/// The first key that `keys` holds twice.
pub fn first_repeated<'a>(keys: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let mut seen = Vec::new();
    keys.into_iter().find(|key| {
        let again = seen.contains(key);
        seen.push(*key);
        again
    })
}

/// The axes of a sweep; the first varies slowest.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// The axes.
    pub axes: Vec<Vary>,
}

impl Grid {
    /// A grid of `axes`; a key varied twice is refused (the later values would silently win).
    pub fn new(axes: Vec<Vary>) -> Result<Self, String> {
        match first_repeated(axes.iter().map(|a| a.key.as_str())) {
            Some(key) => Err(format!("--vary {key} is given twice: vary each key once")),
            None => Ok(Self { axes }),
        }
    }

    /// Number of combinations.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// True without axes.
    pub fn is_empty(&self) -> bool {
        self.axes.is_empty()
    }

    /// Every combination with its index, in a fixed order (the last axis varies fastest).
    pub fn combinations(&self) -> impl Iterator<Item = (usize, Vec<f64>)> + '_ {
        let sizes: Vec<usize> = self.axes.iter().map(|a| a.values.len()).collect();
        (0..self.len()).map(move |index| {
            let values = positions(index, &sizes)
                .iter()
                .zip(&self.axes)
                .map(|(&i, axis)| axis.values[i])
                .collect();
            (index, values)
        })
    }

    /// The `--set` overrides of one combination.
    pub fn overrides(&self, values: &[f64]) -> Vec<String> {
        self.axes
            .iter()
            .zip(values)
            .map(|(axis, v)| format!("{}={v}", axis.key))
            .collect()
    }
}

/// The K-th of N deterministic slices of a sweep: the combinations with index ≡ K − 1 (mod N).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based slice number.
    pub k: usize,
    /// Number of slices.
    pub n: usize,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { k: 1, n: 1 };

    /// Parses `K/N` with 1 ≤ K ≤ N.
    pub fn parse(arg: &str) -> Result<Self, String> {
        let err = || format!("--shard {arg:?}: expected K/N with 1 ≤ K ≤ N, e.g. 3/8");
        let (k, n) = arg.split_once('/').ok_or_else(err)?;
        let k: usize = k.trim().parse().map_err(|_| err())?;
        let n: usize = n.trim().parse().map_err(|_| err())?;
        if k == 0 || n == 0 || k > n {
            return Err(err());
        }
        Ok(Self { k, n })
    }

    /// `--shard auto`: the slice a batch scheduler gives this task, from its variables (`env`
    /// looks one up): a Slurm job array's `SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN` of
    /// `SLURM_ARRAY_TASK_COUNT`, or an indexed Kubernetes Job's `JOB_COMPLETION_INDEX` of
    /// `shards` (`--shards N`). Returns the slice and what it was resolved from, for the
    /// table's provenance.
    pub fn from_scheduler(
        env: &dyn Fn(&str) -> Option<String>,
        shards: Option<usize>,
    ) -> Result<(Self, String), String> {
        let number = |name: &str| -> Result<Option<usize>, String> {
            env(name)
                .map(|v| {
                    v.trim()
                        .parse::<usize>()
                        .map_err(|_| format!("--shard auto: {name}={v:?} is not a whole number"))
                })
                .transpose()
        };
        let slice = |index: usize, count: usize, from: String| {
            if count == 0 || index >= count {
                return Err(format!(
                    "--shard auto: task {index} of {count} is outside the slices ({from})"
                ));
            }
            Ok((
                Self {
                    k: index + 1,
                    n: count,
                },
                from,
            ))
        };
        if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
            let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let count = number("SLURM_ARRAY_TASK_COUNT")?.ok_or(
                "--shard auto: SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not",
            )?;
            let index = id.checked_sub(min).ok_or_else(|| {
                format!(
                    "--shard auto: SLURM_ARRAY_TASK_ID={id} is below SLURM_ARRAY_TASK_MIN={min}"
                )
            })?;
            return slice(index, count, format!("slurm:{id}-{min}/{count}"));
        }
        if let Some(index) = number("JOB_COMPLETION_INDEX")? {
            let count = shards.ok_or(
                "--shard auto: JOB_COMPLETION_INDEX is set; give the Job's completions as --shards N",
            )?;
            return slice(index, count, format!("k8s:{index}/{count}"));
        }
        Err(
            "--shard auto: found none of SLURM_ARRAY_TASK_ID (with SLURM_ARRAY_TASK_MIN and \
             SLURM_ARRAY_TASK_COUNT) or JOB_COMPLETION_INDEX (with --shards N); give --shard K/N"
                .to_string(),
        )
    }

    /// True if combination `index` belongs to this slice.
    pub fn contains(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn auto_shards_come_from_the_schedulers_variables() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |name: &str| {
                pairs
                    .iter()
                    .find(|(k, _)| *k == name)
                    .map(|(_, v)| v.to_string())
            }
        };
        let slurm = env(&[
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_MIN", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "16"),
        ]);
        let (shard, from) = Shard::from_scheduler(&slurm, None).unwrap();
        assert_eq!((shard.k, shard.n), (3, 16));
        assert_eq!(from, "slurm:5-3/16");
        let k8s = env(&[("JOB_COMPLETION_INDEX", "0")]);
        let (shard, _) = Shard::from_scheduler(&k8s, Some(4)).unwrap();
        assert_eq!((shard.k, shard.n), (1, 4));
        assert!(
            Shard::from_scheduler(&k8s, None)
                .unwrap_err()
                .contains("--shards N")
        );
        let past = env(&[("JOB_COMPLETION_INDEX", "4")]);
        assert!(Shard::from_scheduler(&past, Some(4)).is_err());
        let none = Shard::from_scheduler(&env(&[]), None).unwrap_err();
        assert!(none.contains("SLURM_ARRAY_TASK_ID") && none.contains("JOB_COMPLETION_INDEX"));
    }

    use super::*;

    #[test]
    fn vary_spaces_values_evenly_with_both_ends() {
        let v = Vary::parse("terrain.mu=0.05:1.5:30").unwrap();
        assert_eq!(v.values.len(), 30);
        assert_eq!(v.values[0], 0.05);
        assert!((v.values[29] - 1.5).abs() < 1e-15);
        assert_eq!(Vary::parse("a=2:9:1").unwrap().values, vec![2.0]);
        for bad in [
            "mu",
            "mu=1:2",
            "mu=a:2:3",
            "mu=1:2:0",
            "=1:2:3",
            "mu=1:inf:2",
        ] {
            assert!(Vary::parse(bad).unwrap_err().contains("--vary"), "{bad}");
        }
    }

    #[test]
    fn vary_takes_the_forms_of_tune_param_and_over() {
        // Geometric: a gain over three decades in 4 values, ends exact.
        let v = Vary::parse("controller.omega_o=1:1000:4:log").unwrap();
        assert_eq!(v.values, vec![1.0, 10.0, 100.0, 1000.0]);
        let v = Vary::parse("controller.omega_o=5:300:7:log").unwrap();
        let ratios: Vec<f64> = v.values.windows(2).map(|w| w[1] / w[0]).collect();
        let expected = (300.0f64 / 5.0).powf(1.0 / 6.0);
        assert!(
            ratios.iter().all(|r| (r - expected).abs() < 1e-9),
            "{ratios:?}"
        );
        // A list, in the order given.
        let v = Vary::parse("terrain.mu=0.1, 0.5,1").unwrap();
        assert_eq!(v.values, vec![0.1, 0.5, 1.0]);
        assert_eq!(Vary::parse("terrain.mu=0.3").unwrap().values, vec![0.3]);
        for (bad, why) in [
            ("k=0:10:3:log", "start > 0"),
            ("k=1:10:3:lin", "\"lin\" is not \"log\""),
            ("k=0.1,,2", "value 2"),
            ("k=0.1,x", "value 2 \"x\""),
        ] {
            let e = Vary::parse(bad).unwrap_err();
            assert!(e.contains(why) && e.contains("KEY=V1,V2"), "{bad}: {e}");
        }
    }

    #[test]
    fn grid_values_are_the_decimals_a_person_writes() {
        let v = Vary::parse("terrain.mu=0.3:0.6:7").unwrap();
        let text: Vec<String> = v.values.iter().map(|x| format!("{x}")).collect();
        assert_eq!(text, ["0.3", "0.35", "0.4", "0.45", "0.5", "0.55", "0.6"]);
        // The plain interpolation carries noise: the reason for rounding.
        assert_ne!(format!("{}", 0.3 + (0.6 - 0.3) * 3.0 / 6.0), "0.45");
        let v = Vary::parse("controller.omega_o=0:100:4").unwrap();
        assert_eq!(format!("{}", v.values[1]), "33.3333333333");
    }

    #[test]
    fn a_key_varied_twice_is_refused() {
        let axes = vec![
            Vary::parse("a=0:1:2").unwrap(),
            Vary::parse("a=0:2:3").unwrap(),
        ];
        assert!(Grid::new(axes).unwrap_err().contains("twice"));
    }

    #[test]
    fn combinations_are_a_fixed_order_and_shards_partition_them() {
        let grid = Grid {
            axes: vec![
                Vary::parse("a=0:1:2").unwrap(),
                Vary::parse("b=0:2:3").unwrap(),
            ],
        };
        let all: Vec<_> = grid.combinations().collect();
        assert_eq!(all.len(), 6);
        assert_eq!(all[1], (1, vec![0.0, 1.0]), "the last axis varies fastest");
        assert_eq!(all[5], (5, vec![1.0, 2.0]));
        assert_eq!(grid.overrides(&all[4].1), vec!["a=1", "b=1"]);
        let shards: Vec<Shard> = (1..=4).map(|k| Shard { k, n: 4 }).collect();
        for (index, _) in &all {
            assert_eq!(shards.iter().filter(|s| s.contains(*index)).count(), 1);
        }
        assert_eq!(Shard::parse("3/8").unwrap(), Shard { k: 3, n: 8 });
        for bad in ["0/2", "3/2", "x", "1/0"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }
}
