//! `sweep --emit`: the job script that runs a sweep in slices on a cluster and merges them, so
//! that nobody writes the index arithmetic of a job array by hand.

use super::sweep::{Emit, SweepArgs};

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
fn sweep_words(args: &SweepArgs, scenario: &str) -> Vec<String> {
    let mut words = vec!["skidpad".to_string(), "sweep".to_string(), quote(scenario)];
    for set in &args.set {
        words.extend(["--set".to_string(), quote(set)]);
    }
    if let Some(d) = args.duration {
        words.extend(["--duration".to_string(), quote(&d.to_string())]);
    }
    if let Some(t) = args.metric_from {
        words.extend(["--metric-from".to_string(), quote(&t.to_string())]);
    }
    for vary in &args.vary {
        words.extend(["--vary".to_string(), quote(&vary.spec)]);
    }
    words
}

/// The stem of the slices' tables: `--out` without `.csv`, or the scenario's name.
fn stem(args: &SweepArgs, scenario: &str) -> String {
    match &args.out {
        Some(path) => path.with_extension("").to_string_lossy().into_owned(),
        None => format!("{scenario}_sweep"),
    }
}

/// The script for `emit`: `shards` slices into `STEM_K.csv`, then their merge into `STEM.csv`.
pub fn script(emit: Emit, args: &SweepArgs, scenario: &str) -> String {
    let shards = args.shards.unwrap_or(1);
    let stem = stem(args, scenario);
    let sweep = sweep_words(args, scenario).join(" ");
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
