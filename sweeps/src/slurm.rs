//! Slurm submission: a job array of `drtk sweep run` tasks and a dependent merge job.
//!
//! Each array task runs the same command; its shard comes from `SLURM_ARRAY_TASK_ID`,
//! `SLURM_ARRAY_TASK_COUNT` and `SLURM_ARRAY_TASK_MIN` ([`crate::plan::Shard::from_slurm`]) and
//! its threads from `SLURM_CPUS_PER_TASK`. Results go to the spec's output directory, which must
//! be on a file system that every node sees.

use std::path::{Path, PathBuf};

/// Options of the generated scripts.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SlurmOptions {
    /// Array tasks (shards), >= 1.
    pub tasks: usize,
    /// CPUs per task (default 1).
    pub cpus_per_task: usize,
    /// Time limit per task (`--time`), e.g. `01:00:00`.
    pub time: Option<String>,
    /// Partition.
    pub partition: Option<String>,
    /// Job name (default `drtk-sweep`).
    pub job_name: String,
}

/// A Slurm option that would break the scripts.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SlurmError {
    /// A count below 1.
    #[error("--{name} = {value}: must be >= 1")]
    TooSmall {
        /// The option.
        name: &'static str,
        /// Its value.
        value: usize,
    },
    /// A control character (a newline would inject a line into the script), or empty.
    #[error("--{name}: must be non-empty printable text without control characters")]
    BadText {
        /// The option.
        name: &'static str,
    },
}

impl SlurmOptions {
    /// Checks `tasks >= 1`, `cpus_per_task >= 1`, and that the job name, time and partition are
    /// non-empty and free of control characters (each becomes one `#SBATCH` line).
    pub fn validate(&self) -> Result<(), SlurmError> {
        for (name, value) in [("tasks", self.tasks), ("cpus-per-task", self.cpus_per_task)] {
            if value < 1 {
                return Err(SlurmError::TooSmall { name, value });
            }
        }
        let texts = [
            ("job-name", Some(&self.job_name)),
            ("time", self.time.as_ref()),
            ("partition", self.partition.as_ref()),
        ];
        for (name, text) in texts {
            if let Some(t) = text
                && (t.is_empty() || t.chars().any(char::is_control))
            {
                return Err(SlurmError::BadText { name });
            }
        }
        Ok(())
    }
}

/// The scripts written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SlurmScripts {
    /// The job array (`sbatch array.sbatch`).
    pub array: PathBuf,
    /// The merge job, to run after the array.
    pub merge: PathBuf,
    /// `submit.sh`: submits both, the merge depending on the array's success.
    pub submit: PathBuf,
}

fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// The text of the array script.
pub fn array_script(
    exe: &Path,
    spec: &Path,
    workdir: &Path,
    out_dir: &Path,
    o: &SlurmOptions,
) -> String {
    let mut s = String::from("#!/bin/bash\n");
    s += &format!("#SBATCH --job-name={}\n", o.job_name);
    s += &format!("#SBATCH --array=0-{}\n", o.tasks.max(1) - 1);
    s += &format!("#SBATCH --cpus-per-task={}\n", o.cpus_per_task.max(1));
    s += "#SBATCH --ntasks=1\n";
    s += &format!("#SBATCH --chdir={}\n", workdir.display());
    s += &format!(
        "#SBATCH --output={}/slurm/task-%A_%a.log\n",
        out_dir.display()
    );
    if let Some(t) = &o.time {
        s += &format!("#SBATCH --time={t}\n");
    }
    if let Some(p) = &o.partition {
        s += &format!("#SBATCH --partition={p}\n");
    }
    s +=
        "# shard k/n and threads come from SLURM_ARRAY_TASK_ID/COUNT/MIN and SLURM_CPUS_PER_TASK\n";
    s += &format!(
        "exec {} sweep run {} --out {}\n",
        quote(&exe.display().to_string()),
        quote(&spec.display().to_string()),
        quote(&out_dir.display().to_string())
    );
    s
}

/// The text of the merge script.
pub fn merge_script(exe: &Path, workdir: &Path, out_dir: &Path, o: &SlurmOptions) -> String {
    let mut s = String::from("#!/bin/bash\n");
    s += &format!("#SBATCH --job-name={}-merge\n", o.job_name);
    s += "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n";
    s += &format!("#SBATCH --chdir={}\n", workdir.display());
    s += &format!(
        "#SBATCH --output={}/slurm/merge-%j.log\n",
        out_dir.display()
    );
    if let Some(p) = &o.partition {
        s += &format!("#SBATCH --partition={p}\n");
    }
    s += &format!(
        "exec {} sweep merge {}\n",
        quote(&exe.display().to_string()),
        quote(&out_dir.display().to_string())
    );
    s
}

/// The text of `submit.sh`: prints the array's and the merge's job ids.
pub fn submit_script(array: &Path, merge: &Path) -> String {
    format!(
        "#!/bin/bash\nset -euo pipefail\narray=$(sbatch --parsable {})\nmerge=$(sbatch --parsable --dependency=afterok:${{array%%;*}} {})\necho \"array job $array, merge job $merge\"\n",
        quote(&array.display().to_string()),
        quote(&merge.display().to_string())
    )
}

/// Writes the three scripts into `out_dir/slurm/` (absolute paths throughout).
pub fn write_scripts(
    exe: &Path,
    spec: &Path,
    workdir: &Path,
    out_dir: &Path,
    o: &SlurmOptions,
) -> Result<SlurmScripts, crate::layout::RunError> {
    use std::os::unix::fs::PermissionsExt;
    let dir = out_dir.join("slurm");
    std::fs::create_dir_all(&dir).map_err(|cause| crate::layout::RunError::Io {
        path: dir.clone(),
        cause,
    })?;
    let scripts = SlurmScripts {
        array: dir.join("array.sbatch"),
        merge: dir.join("merge.sbatch"),
        submit: dir.join("submit.sh"),
    };
    // each script whole or not at all (a full disk leaves no empty script behind)
    let write = crate::write::write_atomic;
    write(
        &scripts.array,
        array_script(exe, spec, workdir, out_dir, o).as_bytes(),
    )?;
    write(
        &scripts.merge,
        merge_script(exe, workdir, out_dir, o).as_bytes(),
    )?;
    write(
        &scripts.submit,
        submit_script(&scripts.array, &scripts.merge).as_bytes(),
    )?;
    for p in [&scripts.array, &scripts.merge, &scripts.submit] {
        // executable, if it is a regular file (a script written through to a device keeps the
        // device's mode)
        let regular = std::fs::symlink_metadata(p).is_ok_and(|m| m.is_file());
        if regular {
            std::fs::set_permissions(p, std::fs::Permissions::from_mode(0o755)).map_err(
                |cause| crate::layout::RunError::Io {
                    path: p.clone(),
                    cause,
                },
            )?;
        }
    }
    Ok(scripts)
}
