//! The recipes in `recipes/` for running one run as shards on the schedulers users have:
//! GNU parallel is run for real (Debian's `parallel`, installed by `.ci/run` when absent;
//! without it the test says so loudly and passes, unless `RNGHARNESS_REQUIRE_TOOLS=1` makes
//! that a failure); the Slurm script is checked by `bash -n` and for a consistent shard
//! count, and the Kubernetes manifests are parsed as YAML by Debian's Python (`python3-yaml`,
//! also installed by `.ci/run`: a parser the machine has, rather than a crate for one test)
//! and checked for an Indexed Job whose indices are the shards.

use crate::common::{bin, root, stderr};
use serde_json::Value;
use std::process::Command;

fn required() -> bool {
    std::env::var("RNGHARNESS_REQUIRE_TOOLS").is_ok_and(|v| v == "1")
}

/// Whether `tool --version` runs; loudly not (a failure when tools are required).
fn have(tool: &str, package: &str) -> bool {
    let ok = Command::new(tool)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        ok || !required(),
        "RNGHARNESS_REQUIRE_TOOLS=1 but no {tool} on PATH"
    );
    if !ok {
        eprintln!(
            "\n*** WARNING: {tool} is not installed: the recipe was NOT run ***\n\
             *** (apt-get install {package}; .ci/run does)                 ***\n"
        );
    }
    ok
}

#[test]
fn the_gnu_parallel_recipe_runs_shards_and_merges_them() {
    if !have("parallel", "parallel") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let args = [
        "minstd",
        "mt19937",
        "--check",
        "frequency:n=2^16,s=6",
        "--check",
        "serial:n=2^15,s=4,t=3",
        "--check",
        "collision:n=2^14,d=2^10,t=2",
        "--check",
        "period",
    ];
    let o = Command::new("bash")
        .arg(root().join("recipes/gnu-parallel.sh"))
        .args(["2", "out"])
        .args(args)
        .env("RNGHARNESS", env!("CARGO_BIN_EXE_rngharness"))
        .current_dir(d)
        .output()
        .unwrap();
    let one = bin()
        .arg("run")
        .args(args)
        .args(["--json", "one.json", "-q"])
        .current_dir(d)
        .output()
        .unwrap();
    assert!(matches!(one.status.code(), Some(0 | 1)), "{}", stderr(&one));
    assert_eq!(o.status.code(), one.status.code(), "{}", stderr(&o));
    let read =
        |p: &str| -> Value { serde_json::from_slice(&std::fs::read(d.join(p)).unwrap()).unwrap() };
    let (merged, one) = (read("out/merged.json"), read("one.json"));
    assert_eq!(merged["kind"], "run");
    assert_eq!(merged["shard"]["count"], 2);
    assert_eq!(merged["summary"], one["summary"]);
    for (m, o) in merged["generators"]
        .as_array()
        .unwrap()
        .iter()
        .zip(one["generators"].as_array().unwrap())
    {
        for (m, o) in m["checks"]
            .as_array()
            .unwrap()
            .iter()
            .zip(o["checks"].as_array().unwrap())
        {
            for k in ["statistic", "p_value", "verdict", "figures", "samples"] {
                assert_eq!(m[k], o[k], "{} {}: {k}", m["id"], m["params"]);
            }
        }
    }
}

#[test]
fn the_slurm_script_parses_and_its_array_is_its_shards() {
    let path = root().join("recipes/slurm-array.sh");
    let o = Command::new("bash").arg("-n").arg(&path).output().unwrap();
    assert!(o.status.success(), "bash -n: {}", stderr(&o));
    let text = std::fs::read_to_string(&path).unwrap();
    let array = text
        .lines()
        .find_map(|l| l.strip_prefix("#SBATCH --array=0-"))
        .expect("an #SBATCH --array line");
    let last: u32 = array.trim().parse().unwrap();
    assert!(
        text.contains(&format!("SHARDS={}", last + 1)),
        "--array=0-{last} but not SHARDS={}",
        last + 1
    );
    assert!(text.contains(r#"--shard "$SLURM_ARRAY_TASK_ID/$SHARDS""#));
    assert!(text.contains("merge $files --json merged.json"));
    assert!(text.contains("--dependency=\"afterany:$SLURM_ARRAY_JOB_ID\""));
}

/// Every document of a YAML file, as JSON, through Debian's Python; `None` without it.
fn yaml(path: &std::path::Path) -> Option<Vec<Value>> {
    let script =
        "import json, sys, yaml\nprint(json.dumps(list(yaml.safe_load_all(open(sys.argv[1])))))";
    let o = Command::new("/usr/bin/python3")
        .args(["-c", script])
        .arg(path)
        .output();
    match o {
        Ok(o) if o.status.success() => Some(serde_json::from_slice(&o.stdout).unwrap()),
        Ok(o) if !String::from_utf8_lossy(&o.stderr).contains("No module named 'yaml'") => {
            panic!("{}: not YAML: {}", path.display(), stderr(&o))
        }
        _ => {
            assert!(
                !required(),
                "RNGHARNESS_REQUIRE_TOOLS=1 but /usr/bin/python3 has no yaml"
            );
            eprintln!(
                "\n*** WARNING: python3-yaml is not installed: the manifests were NOT parsed ***\n\
                 *** (apt-get install python3-yaml; .ci/run does)                         ***\n"
            );
            None
        }
    }
}

#[test]
fn the_kubernetes_manifests_are_an_indexed_job_and_its_merge() {
    let Some(docs) = yaml(&root().join("recipes/kubernetes-indexed-job.yaml")) else {
        return;
    };
    let job = docs.iter().find(|d| d["kind"] == "Job").expect("a Job");
    let spec = &job["spec"];
    assert_eq!(spec["completionMode"], "Indexed");
    let n = spec["completions"].as_u64().unwrap();
    let pod = &spec["template"]["spec"];
    let claim = pod["volumes"][0]["persistentVolumeClaim"]["claimName"].clone();
    assert!(
        docs.iter()
            .any(|d| d["kind"] == "PersistentVolumeClaim" && d["metadata"]["name"] == claim)
    );
    let shard_cmd = pod["containers"][0]["args"][0].as_str().unwrap();
    assert!(
        shard_cmd.contains(&format!(r#"--shard "$JOB_COMPLETION_INDEX/{n}""#)),
        "{shard_cmd}"
    );
    assert!(shard_cmd.contains(r#"--json "/results/shard-$JOB_COMPLETION_INDEX.json""#));
    let merge = yaml(&root().join("recipes/kubernetes-merge-job.yaml")).unwrap();
    let mpod = &merge[0]["spec"]["template"]["spec"];
    assert_eq!(
        mpod["volumes"][0]["persistentVolumeClaim"]["claimName"],
        claim
    );
    let merge_cmd = mpod["containers"][0]["args"][0].as_str().unwrap();
    assert!(
        merge_cmd.contains(&format!("seq -f '/results/shard-%g.json' 0 {}", n - 1)),
        "{merge_cmd}"
    );
    // The shell lines name the indices the command line expects: shard i of n for i < n.
    let o = bin()
        .args([
            "run",
            "minstd",
            "--check",
            "period",
            "--shard",
            &format!("{}/{n}", n - 1),
            "--json",
            "-",
            "-q",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
}
