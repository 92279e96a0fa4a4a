//! The command line as a user runs it: the real binary, real files.

use crate::common::{graspmap, serve_command, Scratch, Server, Started, BIN};

#[test]
fn evaluate_prints_the_answer_for_the_paper_example() {
    let out = graspmap(&["evaluate", "examples/paper.json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(v["manipulator"], "A");
    assert_eq!(v["results"].as_array().map(Vec::len), Some(16));
    assert_eq!(v["best"]["id"], "6");
    assert_eq!(v["settings"]["normalization"], "global");
}

#[test]
fn pairs_prints_the_requested_number_of_rows() {
    let out = graspmap(&["pairs", "examples/paper.json", "--top", "3"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(v["ranking"].as_array().map(Vec::len), Some(3));
    assert_eq!(v["evaluated"], 960);
    assert_eq!(v["ranking"][0]["ids"], serde_json::json!(["6", "7"]));
}

#[test]
fn bad_input_names_the_field_and_exits_with_status_2() {
    let scratch = Scratch::new("cli");
    let file = scratch.path("bad.json");
    let mut v: serde_json::Value =
        serde_json::from_str(include_str!("../../examples/paper.json")).expect("json");
    v["trajectory"]["samples"] = 1.into();
    v["object"]["mass"] = (-5.0).into();
    std::fs::write(&file, v.to_string()).expect("write");
    let out = graspmap(&["evaluate", file.to_str().expect("utf-8 path")]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/trajectory/samples"), "{err}");
    assert!(err.contains("/object/mass"), "{err}");
    assert!(out.stdout.is_empty());
    let missing = graspmap(&["evaluate", "no-such-file.json"]);
    assert_eq!(missing.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("no-such-file.json"));
}

#[test]
fn an_unknown_manipulator_is_a_clear_error() {
    let out = graspmap(&["evaluate", "examples/paper.json", "--manipulator", "Z"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/manipulator"));
}

/// The ranged settings of `graspmap serve` that are not limits: flag,
/// variable and accepted range.
const SETTING_FLAGS: &[(&str, &str, u64, u64)] = &[
    ("--retry-after", "GRASPMAP_RETRY_AFTER", 1, 3_600),
    ("--job-workers", "GRASPMAP_JOB_WORKERS", 1, 64),
    ("--job-lease", "GRASPMAP_JOB_LEASE", 1, 3_600),
    ("--job-attempts", "GRASPMAP_JOB_ATTEMPTS", 1, 100),
    ("--job-chunk", "GRASPMAP_JOB_CHUNK", 1, 1_000_000_000_000),
];

/// Every ranged flag of `graspmap serve`, its variable and its accepted
/// range: the limits table's rows (the docs' *Limits*) and the settings.
fn ranged_flags() -> Vec<(String, &'static str, u64, u64)> {
    let limits = graspmap::http::limits::table::LIMITS
        .iter()
        .map(|l| (format!("--{}", l.flag), l.variable, l.min, l.max));
    let settings = SETTING_FLAGS
        .iter()
        .map(|&(flag, variable, low, high)| (flag.to_owned(), variable, low, high));
    limits.chain(settings).collect()
}

/// `graspmap serve` with `args` and `envs` on a loopback port 0 and a
/// scratch store: its exit status and stderr if it exits before serving,
/// or `None` (and it is stopped) once it serves.
fn serve(args: &[String], envs: &[(&str, String)]) -> Option<(Option<i32>, String)> {
    let scratch = Scratch::new("cli-serve");
    let mut command = serve_command(&scratch.path("jobs.db"), &["--threads", "1"]);
    command.args(args).envs(envs.iter().map(|(k, v)| (k, v)));
    match Server::spawn(command, scratch.path("stderr")) {
        Started::Serving(server) => {
            drop(server);
            None
        }
        Started::Exited(status, stderr) => Some((status.code(), stderr)),
    }
}

#[test]
fn serve_refuses_a_zero_or_absurd_limit_at_start_naming_the_flag() {
    for (flag, variable, low, high) in ranged_flags() {
        let flag = flag.as_str();
        for bad in [low - 1, high + 1] {
            let by_flag = serve(&[flag.to_owned(), bad.to_string()], &[]);
            let (code, err) = by_flag.unwrap_or_else(|| panic!("{flag} {bad} was accepted"));
            assert_eq!(code, Some(2), "{flag} {bad}: {err}");
            assert!(
                err.contains(flag) && err.contains(&format!("{low}..={high}")),
                "{flag} {bad}: {err}"
            );
        }
        let by_variable = serve(&[], &[(variable, (high + 1).to_string())]);
        let (code, err) = by_variable.unwrap_or_else(|| panic!("{variable} was accepted"));
        assert_eq!(code, Some(2), "{variable}: {err}");
        assert!(err.contains(flag), "{variable}: {err}");
    }
}

#[test]
fn serve_starts_with_every_limit_at_either_end_of_its_range() {
    for end in [0, 1] {
        let args: Vec<String> = ranged_flags()
            .into_iter()
            .flat_map(|(flag, _, low, high)| [flag, [low, high][end].to_string()])
            .collect();
        if let Some((code, err)) = serve(&args, &[]) {
            panic!("serve refused the range's ends ({code:?}): {err}");
        }
    }
}

#[test]
fn urdf_file_is_read_relative_to_the_scenario_file() {
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/ur5-pair.json");
    let scratch = Scratch::new("cli-urdf");
    // From another directory: the example's urdf/ur5.urdf is found beside
    // it, and the spatial scenario is answered (its 44 contact frames).
    let out = std::process::Command::new(BIN)
        .args(["evaluate", example])
        .current_dir(scratch.dir())
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(v["manipulator"], "left");
    assert_eq!(v["results"].as_array().map(Vec::len), Some(44));
    // A copy elsewhere has no urdf/ beside it.
    let text = std::fs::read_to_string(example).expect("the example");
    let copy = scratch.path("copy.json");
    std::fs::write(&copy, &text).expect("write");
    let out = graspmap(&["evaluate", copy.to_str().expect("utf-8 path")]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("/manipulators/0/urdf_file: cannot read"),
        "{err}"
    );
    assert!(
        err.contains("/manipulators/1/urdf_file: cannot read"),
        "{err}"
    );
    // Text and file at once.
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
    v["manipulators"][1]["urdf"] = "<robot name=\"r\"/>".into();
    std::fs::write(&copy, v.to_string()).expect("write");
    let out = graspmap(&["pairs", copy.to_str().expect("utf-8 path")]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("/manipulators/1/urdf_file: is given beside `urdf`"),
        "{err}"
    );
}

#[test]
fn serve_refuses_a_body_budget_smaller_than_the_body_limit() {
    let args = ["--body-limit", "4096", "--max-body-bytes-in-flight", "4095"].map(String::from);
    let (code, err) = serve(&args, &[]).expect("refused");
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("--max-body-bytes-in-flight") && err.contains("--body-limit"),
        "{err}"
    );
    assert!(serve(&args[..2], &[]).is_none(), "4096 alone starts");
}

/// `graspmap serve` in `dir` with the default `--db`, until it serves:
/// its log.
fn serve_in(dir: &std::path::Path, log: std::path::PathBuf) -> String {
    let mut command = serve_command(std::path::Path::new("graspmap.db"), &["--threads", "1"]);
    command.current_dir(dir);
    match Server::spawn(command, log.clone()) {
        Started::Serving(server) => drop(server),
        Started::Exited(status, stderr) => panic!("serve exited ({status}): {stderr}"),
    }
    std::fs::read_to_string(log).expect("the log")
}

#[test]
fn serve_says_which_sqlite_file_it_created_by_its_full_path() {
    let scratch = Scratch::new("cli-default-db");
    let dir = scratch.path("cwd");
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    let file = dir.canonicalize().expect("a full path").join("graspmap.db");
    let first = serve_in(&dir, scratch.path("first.log"));
    assert!(file.exists(), "{first}");
    let named = |text: &str, word: &str| {
        text.lines()
            .any(|l| l.contains(&file.display().to_string()) && l.contains(word))
    };
    assert!(named(&first, "created the SQLite file"), "{first}");
    let again = serve_in(&dir, scratch.path("again.log"));
    assert!(named(&again, "the SQLite file"), "{again}");
    assert!(!again.contains("created the SQLite file"), "{again}");
}

#[test]
fn serve_bounds_notes_by_its_flag_and_answers_the_pointer_and_the_limit() {
    let scratch = Scratch::new("cli-notes");
    let server = Server::start(
        &scratch.path("jobs.db"),
        scratch.path("server.log"),
        &["--max-notes-chars", "5"],
    );
    let with_notes = |notes: &str| {
        let mut v: serde_json::Value =
            serde_json::from_str(include_str!("../../examples/paper.json")).expect("json");
        v["notes"] = notes.into();
        v.to_string()
    };
    let at = server.call("POST", "/v1/evaluate", Some(&with_notes("12345")));
    assert_eq!(at.status, 200, "{}", at.text());
    let job = format!(
        r#"{{"kind":"evaluate","scenario":{}}}"#,
        with_notes("123456")
    );
    for (path, body, pointer) in [
        ("/v1/evaluate", with_notes("123456"), "/notes"),
        ("/v1/jobs", job, "/scenario/notes"),
    ] {
        let past = server.call("POST", path, Some(&body));
        assert_eq!(past.status, 422, "{}", past.text());
        let errors = &past.json()["errors"];
        assert_eq!(errors[0]["pointer"], pointer, "{errors}");
        let detail = errors[0]["detail"].as_str().unwrap_or("");
        assert!(
            detail.contains("at most 5 characters") && detail.contains("got 6"),
            "{detail}"
        );
    }
}
