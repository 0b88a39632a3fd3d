//! The Kubernetes manifests: each validates against the Kubernetes schema offline
//! (`kubernetes-validate --strict`, from examples/requirements.txt), and applying the shards file
//! starts no merge: the shard Job and the merge Job are in files of their own.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

/// The oldest release in which all that these Jobs use is GA (podFailurePolicy: 1.31), and the
/// newest that the pinned kubernetes-validate knows (strict: a field removed since fails there).
const KUBERNETES_VERSIONS: [&str; 2] = ["1.31", "1.37"];

const INSTALL: &str = "install examples/requirements.txt into a virtual environment and put its \
                       bin on PATH (the test command does: target/py)";

/// The three commands, in order, that both files' headers give.
const STEPS: [&str; 3] = [
    "kubectl apply -f deploy/kubernetes/campaign-shards.yaml",
    "kubectl wait --for=condition=complete job/quadviz-campaign --timeout=24h",
    "kubectl apply -f deploy/kubernetes/campaign-merge.yaml",
];

fn kubernetes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("deploy/kubernetes")
}

/// Every YAML file under deploy/kubernetes.
fn manifests() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(kubernetes_dir())
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml" || e == "yml"))
        .collect();
    files.sort();
    files
}

fn validate(files: &[PathBuf], version: &str) -> Output {
    assert!(
        Command::new("kubernetes-validate").arg("--version").output().is_ok(),
        "kubernetes-validate does not run: {INSTALL}"
    );
    crate::common::run(
        Command::new("kubernetes-validate")
            .args(["--strict", "--kubernetes-version", version])
            .args(files),
    )
}

fn text(output: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

/// The documents of a YAML file, parsed by PyYAML (kubernetes-validate's own parser).
fn documents(path: &Path) -> Vec<Value> {
    let output = crate::common::run(
        Command::new("python3")
            .args([
                "-c",
                "import json, sys, yaml; print(json.dumps(list(yaml.safe_load_all(open(sys.argv[1])))))",
            ])
            .arg(path),
    );
    assert!(
        output.status.success(),
        "parsing {} with PyYAML failed ({INSTALL}):\n{}",
        path.display(),
        text(&output)
    );
    serde_json::from_slice(&output.stdout).unwrap()
}

fn job_name(doc: &Value) -> &str {
    doc["metadata"]["name"].as_str().unwrap()
}

/// How kubernetes-validate names a resource: `job/quadviz-campaign`.
fn resource(doc: &Value) -> String {
    format!("{}/{}", doc["kind"].as_str().unwrap().to_lowercase(), job_name(doc))
}

#[test]
fn every_kubernetes_manifest_validates_against_the_schema() {
    let files = manifests();
    for version in KUBERNETES_VERSIONS {
        let output = validate(&files, version);
        let said = text(&output);
        assert!(
            output.status.success(),
            "kubernetes-validate --strict -k {version} failed:\n{said}"
        );
        // An empty file "passes" too: each resource of each file must be named as passed.
        for file in &files {
            let docs = documents(file);
            assert!(!docs.is_empty(), "{}: no resource to validate", file.display());
            for doc in docs {
                let passed = format!(
                    "{} passed for resource {} against version {version}",
                    file.display(),
                    resource(&doc)
                );
                assert!(said.contains(&passed), "no `{passed}` in:\n{said}");
            }
        }
    }
}

#[test]
fn applying_the_shards_starts_no_merge() {
    let dir = kubernetes_dir();
    let shards = documents(&dir.join("campaign-shards.yaml"));
    let merge = documents(&dir.join("campaign-merge.yaml"));
    assert_eq!(shards.len(), 1, "the shards file holds one Job: {shards:?}");
    assert_eq!(merge.len(), 1, "the merge file holds one Job: {merge:?}");
    let (shards, merge) = (&shards[0], &merge[0]);

    assert_eq!(
        (shards["kind"].as_str(), job_name(shards)),
        (Some("Job"), "quadviz-campaign")
    );
    assert_eq!(shards["spec"]["completionMode"], "Indexed");
    let shard_command = shards["spec"]["template"]["spec"]["containers"].to_string();
    assert!(
        !shard_command.contains("merge"),
        "a merge in the shards file: {shard_command}"
    );
    // Kubernetes does not pass the count: --shards must say `completions`.
    let completions = &shards["spec"]["completions"];
    assert!(
        shard_command.contains(&format!("--shards {completions}")),
        "completions {completions}, but: {shard_command}"
    );

    assert_eq!(
        (merge["kind"].as_str(), job_name(merge)),
        (Some("Job"), "quadviz-campaign-merge")
    );
    assert!(
        merge["spec"]["completionMode"].is_null(),
        "an Indexed Job in the merge file"
    );
    let merge_command = merge["spec"]["template"]["spec"]["containers"][0]["command"]
        .as_array()
        .unwrap();
    assert_eq!(merge_command[1..3], ["campaign", "merge"]);
    // A refused merge fails the same way again: it must not be retried on and on.
    assert!(merge["spec"]["backoffLimit"].as_u64().unwrap() <= 1);

    for file in ["campaign-shards.yaml", "campaign-merge.yaml"] {
        let header = std::fs::read_to_string(dir.join(file)).unwrap();
        let at: Vec<Option<usize>> = STEPS.iter().map(|step| header.find(step)).collect();
        assert!(
            at.iter().all(Option::is_some) && at.is_sorted(),
            "{file}'s header does not give {STEPS:?} in order"
        );
    }
}

/// The check can fail: the shards file with a wrong type, or a field the schema does not have,
/// is rejected by the same command.
#[test]
fn an_invalid_manifest_is_rejected() {
    let shards = std::fs::read_to_string(kubernetes_dir().join("campaign-shards.yaml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for (name, from, to, error) in [
        (
            "wrong-type.yaml",
            "completions: 8",
            "completions: \"eight\"",
            "'eight' is not of type",
        ),
        (
            "unknown-field.yaml",
            "  parallelism: 8",
            "  parallelism: 8\n  paralelism: 8",
            "'paralelism' was unexpected",
        ),
    ] {
        assert!(shards.contains(from));
        let path = dir.path().join(name);
        std::fs::write(&path, shards.replacen(from, to, 1)).unwrap();
        for version in KUBERNETES_VERSIONS {
            let output = validate(std::slice::from_ref(&path), version);
            let said = text(&output);
            assert!(!output.status.success(), "{name} passed -k {version}:\n{said}");
            assert!(said.contains(error), "{name}: no `{error}` in:\n{said}");
        }
    }
}
