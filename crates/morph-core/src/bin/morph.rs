//! `morph`: solve a morphing problem file, or write a baseline path.
//!
//! ```text
//! morph solve PROBLEM.json [--method newton|lbfgs|gradient] [--init linear|arap] [--steps N]
//!             [--energy paper|symmetric] [--start PATH.json] [--threads N] [-o PATH.json] [--quiet]
//! morph linear PROBLEM.json [--steps N] [--energy paper|symmetric] [-o PATH.json]
//! morph arap PROBLEM.json [--steps N] [--energy paper|symmetric] [-o PATH.json]
//! ```
//! The path file goes to stdout unless `-o` is given; per-level progress goes to stderr.
//! Exit code 0 on success, 1 on a bad problem or failed solve, 2 on bad usage.
//! `--threads N` (N > 1, or 0 for every core: the Hessian assembly on two threads) needs a
//! build with the `threads` feature (`cargo build --release --features threads`); the
//! default is one thread.

use morph_core::metrics;
use morph_core::output::{parse_path_json, path_json};
use morph_core::solve::Init;
use morph_core::solve::{baseline, solve, SolveOptions};
use morph_core::Problem;
use std::process::ExitCode;

const USAGE: &str = "usage: morph solve|linear|arap PROBLEM.json [--method newton|lbfgs|gradient] \
[--init linear|arap] [--steps N] [--energy paper|symmetric] [--start PATH.json] [--threads N] [-o PATH.json] [--quiet]";

/// Largest `--start` path file read (a path at the problem limits, written with
/// shortest round-trip floats, fits).
const MAX_START_BYTES: usize = 512 * 1024 * 1024;

struct Args {
    command: String,
    input: String,
    output: Option<String>,
    opts: SolveOptions,
    quiet: bool,
    /// A path file to start from (a warm start).
    start: Option<String>,
}

fn parse_args(mut it: impl Iterator<Item = String>) -> Result<Args, String> {
    let command = it.next().ok_or("missing command")?;
    if !matches!(command.as_str(), "solve" | "linear" | "arap") {
        return Err(format!("unknown command '{command}'"));
    }
    let mut input = None;
    let mut output = None;
    let mut opts = SolveOptions::default();
    let mut quiet = false;
    let mut start = None;
    while let Some(a) = it.next() {
        let mut value = |name: &str| it.next().ok_or(format!("{name} needs a value"));
        match a.as_str() {
            "--method" if command == "solve" => opts.method = value("--method")?.parse().map_err(|e| format!("{e}"))?,
            "--init" if command == "solve" => opts.init = value("--init")?.parse().map_err(|e| format!("{e}"))?,
            "--steps" => {
                let v = value("--steps")?;
                opts.steps = Some(v.parse().map_err(|_| format!("--steps: '{v}' is not a whole number"))?);
            }
            "--energy" => opts.energy = Some(value("--energy")?.parse().map_err(|e| format!("{e}"))?),
            "--start" if command == "solve" => start = Some(value("--start")?),
            "--threads" if command == "solve" => {
                let v = value("--threads")?;
                let n: usize = v.parse().map_err(|_| format!("--threads: '{v}' is not a whole number"))?;
                if n != 1 && !morph_core::solve::newton::THREADS_AVAILABLE {
                    return Err("--threads: this morph was built without the `threads` feature \
                        (cargo build --release --features threads)"
                        .into());
                }
                opts.newton.threads = n;
            }
            "-o" | "--output" => output = Some(value("-o")?),
            "--quiet" | "-q" => quiet = true,
            "-h" | "--help" => return Err(String::new()),
            s if s.starts_with('-') => return Err(format!("unknown option '{s}' for '{command}'")),
            s if input.is_none() => input = Some(s.to_string()),
            s => return Err(format!("unexpected argument '{s}'")),
        }
    }
    Ok(Args { command, input: input.ok_or("missing PROBLEM.json")?, output, opts, quiet, start })
}

/// Read a text file of at most `limit` bytes: the size is checked before reading (a
/// regular file's length, then a bounded read for pipes and devices such as /dev/zero),
/// and invalid UTF-8 is reported with its byte offset and line (both 1-based for lines,
/// 0-based for bytes).
fn read_text(path: &str, limit: usize) -> Result<String, String> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| format!("{path}: {e}"))?;
    let too_large = |n: String| format!("{path}: input too large: {n} bytes, the limit is {limit}");
    if let Ok(m) = file.metadata() {
        if m.is_dir() {
            return Err(format!("{path}: is a directory"));
        }
        if m.is_file() && m.len() > limit as u64 {
            return Err(too_large(m.len().to_string()));
        }
    }
    let mut bytes = Vec::new();
    file.take(limit as u64 + 1).read_to_end(&mut bytes).map_err(|e| format!("{path}: {e}"))?;
    if bytes.len() > limit {
        return Err(too_large(format!("more than {limit}")));
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let line = 1 + e.as_bytes()[..at].iter().filter(|&&c| c == b'\n').count();
        format!("{path}: not UTF-8 text: invalid byte at offset {at} (0-based), line {line}")
    })
}

fn run(args: &Args) -> Result<(), String> {
    let text = read_text(&args.input, morph_core::problem::MAX_TEXT_BYTES)?;
    let mut problem = Problem::from_json(&text).map_err(|e| format!("{}: {e}", args.input))?;
    problem.energy = args.opts.energy.unwrap_or(problem.energy);
    let mut opts = args.opts.clone();
    if let Some(p) = &args.start {
        let text = read_text(p, MAX_START_BYTES)?;
        opts.start = Some(parse_path_json(&text).map_err(|e| format!("{p}: {e}"))?.0);
    }
    let quiet = args.quiet;
    let mut last_level = usize::MAX;
    let solution = match args.command.as_str() {
        "solve" => solve(&problem, &opts, &mut |p| {
            if !quiet && p.level != last_level {
                last_level = p.level;
                eprintln!("level {}/{}: {} steps, {} frames", p.level + 1, p.n_levels, p.steps, p.frames);
            }
            true
        }),
        "linear" => baseline(&problem, Init::Linear, args.opts.steps),
        _ => baseline(&problem, Init::Arap, args.opts.steps),
    }
    .map_err(|e| e.to_string())?;
    if !quiet {
        for l in &solution.report.levels {
            let retimed = match l.retime_iterations {
                0 => String::new(),
                k => format!(" (start re-timed: {k} iterations)"),
            };
            eprintln!(
                "  steps {:>4}: {:>4} iterations, U = {:.12e}, |grad| = {:.2e}, {:.1} ms, {:?}{retimed}",
                l.steps, l.iterations, l.energy, l.gradient_norm, l.time_ms, l.stop
            );
        }
        let ratios: Vec<String> = solution.report.smoothness.iter().map(|r| format!("{r:.2}")).collect();
        eprintln!(
            "largest ÷ median step per segment: {}; smallest element area: {:.1} % of key A's",
            ratios.join(", "),
            100.0 * solution.report.smallest_area_ratio
        );
        for n in &solution.report.notes {
            eprintln!("note: {n}");
        }
        eprintln!(
            "U = {:.15e} ({} frames, {:.1} ms)",
            solution.energy, solution.path.n_frames, solution.report.total_ms
        );
    }
    let m = metrics::compute(&problem, solution.report.energy, &solution.path);
    let json = path_json(&solution, Some(&m.to_json()));
    match &args.output {
        Some(p) => std::fs::write(p, json + "\n").map_err(|e| format!("{p}: {e}"))?,
        None => {
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            // A closed pipe (`morph … | head`) is not an error of ours.
            match writeln!(out, "{json}") {
                Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => return Err(format!("stdout: {e}")),
                _ => {}
            }
        }
    }
    if !solution.report.converged {
        // Exit 0 only with every number finite and every frame valid: the notes say which.
        let why = solution.report.notes.join("; ");
        return Err(format!("no valid converged result ({why}); the best path found was written"));
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = match parse_args(std::env::args().skip(1)) {
        Ok(a) => a,
        Err(e) => {
            if e.is_empty() {
                println!("{USAGE}");
                return ExitCode::SUCCESS;
            }
            eprintln!("morph: {e}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("morph: {e}");
            ExitCode::from(1)
        }
    }
}
