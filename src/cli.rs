//! The command line: `graspmap evaluate FILE`, `graspmap pairs FILE`,
//! `graspmap serve`. Answers go to stdout as the JSON bodies of SPEC §6;
//! bad input goes to stderr, one `pointer: detail` line per problem, with
//! exit status 2.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;

use clap::{Parser, Subcommand};
use serde::Serialize;

use crate::api::scenario::{
    parse_json, EvaluateRequest, FieldError, Limits, PairsRequest, ParseError,
};
use crate::api::work;
use crate::compute::Pool;

/// The most ranking rows the command line answers (it has no HTTP limits).
const CLI_MAX_TOP: usize = 1_000_000;

/// Grasp planning with the Multiple Aspect Grasp (MAG) index.
#[derive(Debug, Parser)]
#[command(name = "graspmap", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// One arm: every candidate × branch (the body of `POST /v1/evaluate`).
    Evaluate {
        /// A scenario file (JSON, SPEC §5), e.g. examples/paper.json.
        file: PathBuf,
        /// The arm to evaluate (default: the request's, else the first).
        #[arg(long)]
        manipulator: Option<String>,
        /// CPU threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
    },
    /// Cooperating arms: the ranking of pairs (the body of `POST /v1/pairs`).
    Pairs {
        /// A scenario file (JSON, SPEC §5), e.g. examples/paper.json.
        file: PathBuf,
        /// Ranking rows to print (default: the request's, else 20).
        #[arg(long)]
        top: Option<u64>,
        /// The cooperating arms, comma-separated (default: the first two).
        #[arg(long, value_delimiter = ',')]
        arms: Option<Vec<String>>,
        /// CPU threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
    },
}

/// Bad input or a failure, as the command line reports it.
enum Failure {
    Input(Vec<FieldError>),
    Other(String),
}

fn read<T: serde::de::DeserializeOwned>(file: &PathBuf) -> Result<T, Failure> {
    let bytes = std::fs::read(file)
        .map_err(|e| Failure::Other(format!("cannot read {}: {e}", file.display())))?;
    parse_json(&bytes).map_err(|e| match e {
        ParseError::Syntax { detail } => Failure::Input(vec![FieldError {
            pointer: String::new(),
            detail: format!("malformed JSON: {detail}"),
        }]),
        ParseError::Data(errors) => Failure::Input(errors),
    })
}

fn pool(threads: usize) -> Result<Pool, Failure> {
    Pool::new(threads).map_err(|e| Failure::Other(format!("cannot start the CPU pool: {e}")))
}

fn print(body: &impl Serialize) -> Result<(), Failure> {
    let text = serde_json::to_string_pretty(body).map_err(|e| Failure::Other(e.to_string()))?;
    println!("{text}");
    Ok(())
}

fn run(cli: Cli) -> Result<(), Failure> {
    let limits = Limits::default();
    match cli.command {
        Command::Evaluate {
            file,
            manipulator,
            threads,
        } => {
            let mut req: EvaluateRequest = read(&file)?;
            if manipulator.is_some() {
                req.manipulator = manipulator;
            }
            let w = req.validate(&limits).map_err(Failure::Input)?;
            print(&work::evaluate(&pool(threads)?, &w.scenario, w.arm))
        }
        Command::Pairs {
            file,
            top,
            arms,
            threads,
        } => {
            let mut req: PairsRequest = read(&file)?;
            if top.is_some() {
                req.top = top;
            }
            if arms.is_some() {
                req.arms = arms;
            }
            let w = req.validate(&limits, CLI_MAX_TOP).map_err(Failure::Input)?;
            let stop = AtomicBool::new(false);
            let answer = work::rank(&pool(threads)?, &w.scenario, &w.arms, w.top, &stop, &|_| {})
                .map_err(|e| Failure::Other(e.to_string()))?;
            print(&answer)
        }
    }
}

/// Runs the command line; the exit status is 0 on success, 2 on bad input,
/// 1 on any other failure.
pub fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(errors)) => {
            eprintln!("graspmap: the scenario is not valid:");
            for e in errors {
                let at = if e.pointer.is_empty() {
                    "(body)"
                } else {
                    e.pointer.as_str()
                };
                eprintln!("  {at}: {}", e.detail);
            }
            ExitCode::from(2)
        }
        Err(Failure::Other(message)) => {
            eprintln!("graspmap: {message}");
            ExitCode::FAILURE
        }
    }
}
