//! `sweep --emit`: the job script that runs a sweep in slices on a cluster and merges them, so
//! that nobody writes the index arithmetic of a job array by hand.

/// The batch systems `--emit` writes for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Emit {
    /// An sbatch job array and a merge job that runs after it (afterok).
    Slurm,
    /// A GNU parallel line, then the merge.
    Parallel,
}

/// The sweep that a job script runs in slices: what makes every slice the same sweep.
pub struct Job<'a> {
    /// The scenario as given on the command line.
    pub scenario: &'a str,
    /// `--set` overrides.
    pub set: &'a [String],
    /// `--duration` [s].
    pub duration: Option<f64>,
    /// `--metric-from` [s].
    pub metric_from: Option<f64>,
    /// Each `--vary` as written.
    pub vary: Vec<&'a str>,
    /// `--out`: the merged table.
    pub out: Option<&'a std::path::Path>,
    /// `--shards`: the number of slices.
    pub shards: u32,
}

/// A word quoted for the shell: as it is where it is safe, else in single quotes.
fn quote(word: &str) -> String {
    let safe = |c: char| c.is_ascii_alphanumeric() || "._-/:=,+@%".contains(c);
    if !word.is_empty() && word.chars().all(safe) {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

/// The arguments that make one slice the same sweep: scenario, fixed values and the grid.
fn sweep_words(job: &Job) -> Vec<String> {
    let mut words = vec![
        "skidpad".to_string(),
        "sweep".to_string(),
        quote(job.scenario),
    ];
    for set in job.set {
        words.extend(["--set".to_string(), quote(set)]);
    }
    if let Some(d) = job.duration {
        words.extend(["--duration".to_string(), quote(&d.to_string())]);
    }
    if let Some(t) = job.metric_from {
        words.extend(["--metric-from".to_string(), quote(&t.to_string())]);
    }
    for vary in &job.vary {
        words.extend(["--vary".to_string(), quote(vary)]);
    }
    words
}

/// The stem of the slices' tables: `--out` without `.csv`, or the scenario's name.
fn stem(job: &Job) -> String {
    match job.out {
        Some(path) => path.with_extension("").to_string_lossy().into_owned(),
        None => format!("{}_sweep", job.scenario),
    }
}

/// The script for `emit`: `shards` slices into `STEM_K.csv`, then their merge into `STEM.csv`.
pub fn script(emit: Emit, job: &Job) -> String {
    let (shards, scenario) = (job.shards, job.scenario);
    let stem = stem(job);
    let sweep = sweep_words(job).join(" ");
    let merged = quote(&format!("{stem}.csv"));
    let slices = format!("{}_*.csv", quote(&stem));
    let merge = format!("skidpad sweep --merge {slices} --out {merged}");
    match emit {
        Emit::Slurm => {
            let name = quote(&format!("skidpad-{scenario}"));
            let log = quote(&format!("{stem}_%a.log"));
            format!(
                "#!/bin/bash\n\
                 # skidpad sweep of {scenario} in {shards} slices on Slurm, then their merge into\n\
                 # {stem}.csv. Save this as a file and run it with bash where sbatch works.\n\
                 set -euo pipefail\n\
                 array=$(sbatch --parsable <<'SKIDPAD'\n\
                 #!/bin/bash\n\
                 #SBATCH --job-name={name}\n\
                 #SBATCH --array=1-{shards}\n\
                 #SBATCH --output={log}\n\
                 {sweep} --shard auto --out {}\"_${{SLURM_ARRAY_TASK_ID}}.csv\"\n\
                 SKIDPAD\n\
                 )\n\
                 sbatch --dependency=\"afterok:${{array%%;*}}\" <<'SKIDPAD'\n\
                 #!/bin/bash\n\
                 #SBATCH --job-name={name}-merge\n\
                 {merge}\n\
                 SKIDPAD\n",
                quote(&stem)
            )
        }
        Emit::Parallel => format!(
            "seq 1 {shards} | parallel -q {sweep} --shard {{}}/{shards} --out {}_{{}}.csv && {merge}\n",
            quote(&stem)
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::quote;

    #[test]
    fn words_are_quoted_only_where_the_shell_would_change_them() {
        assert_eq!(
            quote("controller.omega_o=10:200:20"),
            "controller.omega_o=10:200:20"
        );
        assert_eq!(quote("terrain.patches=[]"), "'terrain.patches=[]'");
        assert_eq!(quote("it's"), r"'it'\''s'");
    }
}
