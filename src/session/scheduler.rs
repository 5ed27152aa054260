//! `--shard auto`: which shard this process is, as a batch scheduler's array job says in its
//! environment (Slurm job arrays, Kubernetes Indexed Jobs, AWS Batch array jobs).

use super::options::Shard;

/// `--shard I/N`, or `--shard auto` / `auto/N` (the count given where the scheduler does not
/// export it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShardSpec {
    Fixed(Shard),
    Auto { count: Option<u64> },
}

impl std::str::FromStr for ShardSpec {
    type Err = super::options::OptionError;
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text.strip_prefix("auto") {
            Some("") => Ok(Self::Auto { count: None }),
            Some(rest) => {
                let count =
                    rest.strip_prefix('/').and_then(|n| n.trim().parse::<u64>().ok()).filter(|&n| n > 0);
                match count {
                    Some(count) => Ok(Self::Auto { count: Some(count) }),
                    None => Err(super::options::OptionError {
                        text: text.to_string(),
                        why: "expected auto, auto/N (N at least 1) or I/N".to_string(),
                    }),
                }
            }
            None => text.parse().map(Self::Fixed),
        }
    }
}

/// Why `--shard auto` cannot tell the shard (the message names the variables it read).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct ShardError(String);

impl From<String> for ShardError {
    fn from(message: String) -> Self {
        Self(message)
    }
}

/// The shard, and where it came from (a line for stderr) when the scheduler gave it.
pub type Resolved = (Shard, Option<String>);

impl ShardSpec {
    /// The shard this process flies; `env` reads a variable of the environment.
    pub fn resolve(self, env: impl Fn(&str) -> Option<String>) -> Result<Resolved, ShardError> {
        let count = match self {
            Self::Fixed(shard) => return Ok((shard, None)),
            Self::Auto { count } => count,
        };
        let (shard, source) = if let Some(id) = env("SLURM_ARRAY_TASK_ID") {
            slurm(&id, &env, count)?
        } else if let Some(index) = env("JOB_COMPLETION_INDEX") {
            kubernetes(&index, count)?
        } else if let Some(index) = env("AWS_BATCH_JOB_ARRAY_INDEX") {
            aws_batch(&index, &env, count)?
        } else {
            return Err("--shard auto: none of SLURM_ARRAY_TASK_ID (Slurm), JOB_COMPLETION_INDEX \
                        (Kubernetes) or AWS_BATCH_JOB_ARRAY_INDEX (AWS Batch) is set; give --shard I/N"
                .to_string()
                .into());
        };
        if shard.index == 0 || shard.index > shard.count {
            return Err(
                format!("--shard auto: {source} gives shard {} of {}", shard.index, shard.count).into()
            );
        }
        Ok((shard, Some(format!("--shard auto: shard {}/{} from {source}", shard.index, shard.count))))
    }
}

fn whole(name: &str, text: &str) -> Result<u64, ShardError> {
    text.trim()
        .parse::<u64>()
        .map_err(|_| format!("--shard auto: {name}={text:?} is not a whole number").into())
}

/// The count the scheduler says, checked against the one `auto/N` gives.
fn agreed_count(said: u64, given: Option<u64>, source: &str) -> Result<u64, ShardError> {
    match given {
        Some(given) if given != said => {
            Err(format!("--shard auto/{given}: the scheduler says {said} tasks ({source})").into())
        }
        _ => Ok(said),
    }
}

/// A Slurm job array task: shard (ID − MIN) / STEP + 1 of COUNT, any base and step.
fn slurm(
    id: &str,
    env: &impl Fn(&str) -> Option<String>,
    given: Option<u64>,
) -> Result<(Shard, String), ShardError> {
    let id = whole("SLURM_ARRAY_TASK_ID", id)?;
    let needed = |name: &str| {
        env(name).ok_or_else(|| format!("--shard auto: SLURM_ARRAY_TASK_ID is set but {name} is not"))
    };
    let min = whole("SLURM_ARRAY_TASK_MIN", &needed("SLURM_ARRAY_TASK_MIN")?)?;
    let count = whole("SLURM_ARRAY_TASK_COUNT", &needed("SLURM_ARRAY_TASK_COUNT")?)?;
    let step = env("SLURM_ARRAY_TASK_STEP").map_or(Ok(1), |s| whole("SLURM_ARRAY_TASK_STEP", &s))?;
    let source = format!("SLURM_ARRAY_TASK_ID={id} (MIN {min}, STEP {step}, COUNT {count})");
    if step == 0 || id < min || !(id - min).is_multiple_of(step) {
        return Err(format!("--shard auto: {source} is not a task of the array").into());
    }
    let count = agreed_count(count, given, &source)?;
    Ok((Shard { index: (id - min) / step + 1, count }, source))
}

/// A Kubernetes Indexed Job: a 0-based index; the count is not exported, so `auto/N` gives it.
fn kubernetes(index: &str, given: Option<u64>) -> Result<(Shard, String), ShardError> {
    let index = whole("JOB_COMPLETION_INDEX", index)?;
    let count = given.ok_or_else(|| {
        "--shard auto: JOB_COMPLETION_INDEX is set but Kubernetes does not export the job's \
         completions: give --shard auto/N"
            .to_string()
    })?;
    Ok((Shard { index: index + 1, count }, format!("JOB_COMPLETION_INDEX={index}")))
}

/// An AWS Batch array job: a 0-based index of SIZE.
fn aws_batch(
    index: &str,
    env: &impl Fn(&str) -> Option<String>,
    given: Option<u64>,
) -> Result<(Shard, String), ShardError> {
    let index = whole("AWS_BATCH_JOB_ARRAY_INDEX", index)?;
    let size = env("AWS_BATCH_JOB_ARRAY_SIZE").ok_or_else(|| {
        ShardError::from(
            "--shard auto: AWS_BATCH_JOB_ARRAY_INDEX is set but AWS_BATCH_JOB_ARRAY_SIZE is not".to_string(),
        )
    })?;
    let size = whole("AWS_BATCH_JOB_ARRAY_SIZE", &size)?;
    let source = format!("AWS_BATCH_JOB_ARRAY_INDEX={index} (SIZE {size})");
    let count = agreed_count(size, given, &source)?;
    Ok((Shard { index: index + 1, count }, source))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn resolve(spec: &str, vars: &[(&str, &str)]) -> Result<(u64, u64), ShardError> {
        let spec: ShardSpec =
            spec.parse().map_err(|e: super::super::options::OptionError| ShardError(e.why))?;
        let env = |name: &str| vars.iter().find(|(k, _)| *k == name).map(|(_, v)| v.to_string());
        spec.resolve(env).map(|(s, _)| (s.index, s.count))
    }

    #[test]
    fn slurm_arrays_of_any_base_and_step() {
        let slurm = |id: &str, min: &str, step: Option<&str>| {
            let mut vars = vec![
                ("SLURM_ARRAY_TASK_ID", id),
                ("SLURM_ARRAY_TASK_MIN", min),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
            ];
            vars.extend(step.map(|s| ("SLURM_ARRAY_TASK_STEP", s)));
            resolve("auto", &vars)
        };
        assert_eq!(slurm("1", "1", None), Ok((1, 4)));
        assert_eq!(slurm("4", "1", None), Ok((4, 4)));
        assert_eq!(slurm("0", "0", Some("1")), Ok((1, 4)));
        assert_eq!(slurm("16", "10", Some("2")), Ok((4, 4)), "--array=10-16:2");
        assert!(slurm("11", "10", Some("2")).is_err(), "not a task of 10-16:2");
        assert!(slurm("18", "10", Some("2")).unwrap_err().to_string().contains("shard 5 of 4"));
        assert!(slurm("x", "1", None).unwrap_err().to_string().contains("not a whole number"));
        assert!(
            resolve("auto", &[("SLURM_ARRAY_TASK_ID", "3")])
                .unwrap_err()
                .to_string()
                .contains("SLURM_ARRAY_TASK_MIN")
        );
    }

    #[test]
    fn kubernetes_needs_the_count_and_aws_batch_gives_it() {
        assert_eq!(resolve("auto/8", &[("JOB_COMPLETION_INDEX", "0")]), Ok((1, 8)));
        assert_eq!(resolve("auto/8", &[("JOB_COMPLETION_INDEX", "7")]), Ok((8, 8)));
        assert!(
            resolve("auto", &[("JOB_COMPLETION_INDEX", "0")]).unwrap_err().to_string().contains("auto/N")
        );
        assert!(resolve("auto/8", &[("JOB_COMPLETION_INDEX", "8")]).is_err());
        let aws = [("AWS_BATCH_JOB_ARRAY_INDEX", "2"), ("AWS_BATCH_JOB_ARRAY_SIZE", "3")];
        assert_eq!(resolve("auto", &aws), Ok((3, 3)));
        assert!(resolve("auto/4", &aws).unwrap_err().to_string().contains("says 3"));
    }

    #[test]
    fn nothing_set_is_refused_and_fixed_shards_ignore_the_environment() {
        assert!(resolve("auto", &[]).unwrap_err().to_string().contains("none of SLURM_ARRAY_TASK_ID"));
        assert_eq!(resolve("2/5", &[("JOB_COMPLETION_INDEX", "0")]), Ok((2, 5)));
        assert!(resolve("auto/0", &[]).is_err());
        assert!(resolve("autox", &[]).is_err());
    }
}
