//! `oaca`: wires the library layers to the command line. All the work is in oaca-lab.

use clap::{Parser, Subcommand};

/// `println!` that cannot panic: what the commands print reports work that is already in
/// files (or is `oaca verify`'s verdict, also in the exit code), so a closed pipe (`| head`)
/// or a full disk loses lines, never the run.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// `print!` likewise.
macro_rules! say_raw {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), $($arg)*);
    }};
}
use oaca_control::{OacaParams, StatefulOaca};
use oaca_dynamics::Model;
use oaca_lab::config::{Experiment, RobotConfig};
use oaca_lab::query::{answer, parse_list, Query};
use oaca_lab::robot::LoadedRobot;
use oaca_lab::run::run;
use oaca_report::paper::run_paper;
use oaca_report::write_run;
use oaca_robot::Robot;
use oaca_verify::campaign::Campaign;
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "oaca",
    version,
    about = "Overshoot-avoiding control for rigid robots: the paper's experiments, single runs and dynamics queries"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run every experiment of the article: Table III, Figs. 4-11 and a report.
    Paper {
        /// Output directory.
        #[arg(long, default_value = "results/paper")]
        out: PathBuf,
    },
    /// Run one experiment described by a TOML file (see examples/).
    Run {
        config: PathBuf,
        /// Output directory (default: the config's `output`, else results/<name>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Print the dynamics of a robot at one state as JSON.
    Dynamics(DynamicsArgs),
    /// Time the dynamics algorithms.
    #[command(subcommand)]
    Bench(BenchCommand),
    /// Run the OACA law on one axis in exact error space; CSV on stdout.
    Axis(AxisArgs),
    /// Check the OACA guarantee at scale.
    #[command(subcommand)]
    Verify(VerifyCommand),
    /// Run many experiments: grids and random draws of a base config's keys.
    #[command(subcommand)]
    Sweep(SweepCommand),
}

#[derive(Subcommand)]
enum SweepCommand {
    /// Run a sweep (or one shard of it) into DIR/results.parquet and DIR/results.csv,
    /// continuing the work a killed run left there.
    Run {
        sweep: PathBuf,
        /// Output directory (default: results/<name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: one per core).
        #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
        jobs: Option<u16>,
        /// Run only the runs with run % N == K - 1 (K from 1), for a cluster's array job.
        #[arg(long, value_name = "K/N")]
        shard: Option<oaca_sweep::Shard>,
        /// Discard the earlier work in the output directory first.
        #[arg(long)]
        restart: bool,
        /// Then write the report, as `oaca sweep report` does.
        #[arg(long)]
        report: bool,
    },
    /// Merge the directories of every shard of a sweep into OUT, as if run whole.
    Merge {
        out: PathBuf,
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
    },
    /// Write DIR/report.md and a self-contained DIR/report.html from a finished sweep's
    /// results: the worst cases, OACA against the others run for run, and figures.
    Report { dir: PathBuf },
    /// Print one run's config as TOML, to rerun it with `oaca run`.
    Config {
        sweep: PathBuf,
        /// The run's number (the results' `run` column).
        #[arg(long)]
        run: u64,
    },
}

#[derive(clap::Args)]
struct AxisArgs {
    /// Critically damped gain α (1/s).
    #[arg(long, allow_hyphen_values = true)]
    alpha: f64,
    /// Control period h (s); α h must be at most 1.
    #[arg(long, allow_hyphen_values = true)]
    period: f64,
    /// Bound on |ë| (units/s²); none by default.
    #[arg(long, allow_hyphen_values = true)]
    accel_bound: Option<f64>,
    /// Arrival box: |e| ≤ T and |ė| ≤ α T count as arrived (PD applies).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    position_tolerance: f64,
    /// Share of the braking bound held back for model error (0 to 0.5).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    margin: f64,
    /// Initial error.
    #[arg(long, allow_hyphen_values = true)]
    e0: f64,
    /// Initial error rate.
    #[arg(long, allow_hyphen_values = true)]
    de0: f64,
    /// Periods to run (at most 10⁷). Prints N + 1 rows: the samples k = 0..N, each with the
    /// error acceleration held from it (the last is the command the law would hold next).
    #[arg(long, default_value_t = 10_000)]
    periods: u64,
}

#[derive(Subcommand)]
enum VerifyCommand {
    /// The law on one axis: one-period induction cases over the strata, and full runs.
    Axis {
        /// One-period cases.
        #[arg(long)]
        cases: u64,
        /// Full runs, each until it converges.
        #[arg(long, default_value_t = 0)]
        runs: u64,
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// The law on a full arm with the exact model: starts inside the region and target
    /// jumps ahead of the moving arm, checked per joint and stretch at every RK4 substep.
    Arm(VerifyArmArgs),
    /// What OACA's margin buys: one axis whose plant brakes short of the command, the
    /// worst crossing for each margin, shortfall and α h, against δ = 2 ρ A h².
    Margin {
        /// Starts per row.
        #[arg(long, default_value_t = 200)]
        starts: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
}

#[derive(clap::Args)]
struct VerifyArmArgs {
    /// A built-in robot: two-link (the paper's arm).
    #[arg(long, default_value = "two-link", conflicts_with = "urdf")]
    robot: String,
    /// A URDF robot instead.
    #[arg(long)]
    urdf: Option<PathBuf>,
    #[arg(long)]
    runs: u64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(Subcommand)]
enum BenchCommand {
    /// RNEA, CRBA (full symmetric matrix) and ABA of a URDF robot: ~100k calls over 256
    /// random states within the joint limits, median of 5 rounds. The last line is JSON.
    Dynamics {
        #[arg(long)]
        urdf: PathBuf,
        /// Calls per round.
        #[arg(long, default_value_t = 100_000)]
        calls: usize,
        #[arg(long, default_value_t = 5)]
        rounds: usize,
    },
    /// Run a sweep with 1 worker and with J, alternating, in temporary directories: runs per
    /// second (metrics only) of the fastest round of each, and the speed-up, taken in one
    /// run. The last line is JSON.
    Sweep {
        sweep: PathBuf,
        /// Workers of the second pass (default: one per core).
        #[arg(long, value_parser = clap::value_parser!(u16).range(2..))]
        jobs: Option<u16>,
        /// Rounds of each (the fastest counts: a shared machine only slows a round down).
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u16).range(1..))]
        rounds: u16,
    },
    /// One control period: OACA's joint-space computed-torque update (α = 40, h = 1 ms, a
    /// state mid-approach) and the plant at its default substeps, median of rounds, and
    /// whole 5 s runs per period. The last line is JSON.
    Control(BenchControlArgs),
}

#[derive(clap::Args)]
struct BenchControlArgs {
    /// A built-in robot: two-link (the paper's arm).
    #[arg(long, default_value = "two-link", conflicts_with = "urdf")]
    robot: String,
    /// A URDF robot instead.
    #[arg(long)]
    urdf: Option<PathBuf>,
    /// Keep the URDF's torque, position and velocity limits in the controller
    /// (`ComputedTorque::with_limits`) and the plant; the two-link arm has none.
    #[arg(long)]
    limits: bool,
    /// Calls per round.
    #[arg(long, default_value_t = oaca_lab::timing::DEFAULT_CALLS_PER_ROUND)]
    calls: usize,
    /// Whole runs per round.
    #[arg(long, default_value_t = oaca_lab::timing::DEFAULT_RUNS_PER_ROUND)]
    runs: usize,
    #[arg(long, default_value_t = oaca_lab::timing::DEFAULT_ROUNDS)]
    rounds: usize,
}

#[derive(clap::Args)]
struct DynamicsArgs {
    /// A built-in robot: two-link (the paper's arm).
    #[arg(long, default_value = "two-link", conflicts_with = "urdf")]
    robot: String,
    /// A URDF robot instead: joints in depth-first order, gravity (0, 0, -9.81) by default.
    #[arg(long)]
    urdf: Option<PathBuf>,
    /// Joint positions, comma-separated.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "batch")]
    q: Option<String>,
    /// Joint velocities.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "batch")]
    v: Option<String>,
    /// Joint accelerations.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "batch")]
    a: Option<String>,
    /// Joint torques: adds forward dynamics (`qdd`).
    #[arg(long, allow_hyphen_values = true)]
    tau: Option<String>,
    /// Gravity vector GX,GY,GZ (m/s²). The two-link arm takes only (0, -g, 0).
    #[arg(long, allow_hyphen_values = true)]
    gravity: Option<String>,
    /// One JSON object {"q":[..],"v":[..],"a":[..],"tau":[..]} per line; one answer per line.
    #[arg(long, conflicts_with_all = ["q", "v", "a", "tau"])]
    batch: Option<PathBuf>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Paper { out } => paper(&out),
        Command::Run { config, out } => run_one(&config, out),
        Command::Dynamics(args) => dynamics(&args),
        Command::Bench(BenchCommand::Dynamics {
            urdf,
            calls,
            rounds,
        }) => bench_dynamics(&urdf, calls, rounds),
        Command::Bench(BenchCommand::Sweep {
            sweep,
            jobs,
            rounds,
        }) => bench_sweep(&sweep, jobs, rounds),
        Command::Bench(BenchCommand::Control(args)) => bench_control(&args),
        Command::Axis(args) => axis(&args),
        Command::Verify(VerifyCommand::Axis { cases, runs, seed }) => {
            verify_axis(Campaign { cases, runs, seed })
        }
        Command::Verify(VerifyCommand::Arm(args)) => verify_arm(&args),
        Command::Verify(VerifyCommand::Margin { starts, seed }) => verify_margin(starts, seed),
        Command::Sweep(SweepCommand::Run {
            sweep,
            out,
            jobs,
            shard,
            restart,
            report,
        }) => sweep_run(&sweep, out, jobs.map(usize::from), shard, restart).and_then(|dir| {
            if report {
                sweep_report(&dir)
            } else {
                Ok(())
            }
        }),
        Command::Sweep(SweepCommand::Merge { out, dirs }) => sweep_merge(&out, &dirs),
        Command::Sweep(SweepCommand::Report { dir }) => sweep_report(&dir),
        Command::Sweep(SweepCommand::Config { sweep, run }) => sweep_config(&sweep, run),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

fn paper(out: &Path) -> Result<(), String> {
    let start = std::time::Instant::now();
    let summary = run_paper(out, &mut |line| say!("{line}")).map_err(|e| e.to_string())?;
    say!("\n{}", summary.table3);
    say!(
        "wrote {} (report.html, report.md, table3.csv, runs/, fig04..fig11) in {:.2} s",
        summary.out.display(),
        start.elapsed().as_secs_f64()
    );
    if summary.failures.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "some runs stopped early:\n  {}",
            summary.failures.join("\n  ")
        ))
    }
}

fn run_one(config: &Path, out: Option<PathBuf>) -> Result<(), String> {
    let text = std::fs::read_to_string(config)
        .map_err(|e| format!("cannot read {}: {e}", config.display()))?;
    let base = config.parent().unwrap_or(Path::new("."));
    let exp =
        Experiment::from_toml(&text, base).map_err(|e| format!("{}: {e}", config.display()))?;
    let dir = out
        .or(exp.output.clone())
        .unwrap_or_else(|| Path::new("results").join(&exp.name));
    let result = run(&exp).map_err(|e| format!("{}: {e}", config.display()))?;
    let summary = write_run(&result, &dir).map_err(|e| e.to_string())?;
    say!("{summary}");
    say!(
        "wrote {} (run.csv, summary.json, tracking.png/svg)",
        dir.display()
    );
    match result.halt {
        None => Ok(()),
        Some(stop) => Err(format!(
            "{stop} (the samples up to then are in {})",
            dir.join("run.csv").display()
        )),
    }
}

fn sweep_run(
    sweep: &Path,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    shard: Option<oaca_sweep::Shard>,
    restart: bool,
) -> Result<PathBuf, String> {
    let plan = oaca_sweep::Plan::load(sweep).map_err(|e| e.to_string())?;
    let name = plan.file.name.clone();
    let opts = oaca_sweep::Options {
        out: out.unwrap_or_else(|| Path::new("results").join(&name)),
        jobs,
        shard,
        restart,
    };
    let progress = SweepProgress::new(&name);
    let outcome = oaca_sweep::run(&plan, &opts, &progress).map_err(|e| e.to_string());
    progress.finish();
    let o = outcome?;
    let part = shard.map_or(String::new(), |s| format!(" shard {s}"));
    say!(
        "sweep {name}{part}: {} runs, {} stopped, {} computed now in {:.1} s; results in {} (results.parquet, results.csv)",
        o.runs,
        o.stopped,
        o.computed,
        o.seconds,
        o.dir.display()
    );
    Ok(o.dir)
}

fn sweep_report(dir: &Path) -> Result<(), String> {
    let w = oaca_report::sweep::write_sweep_report(dir).map_err(|e| e.to_string())?;
    say!(
        "wrote {} and {} ({} figures)",
        w.markdown.display(),
        w.html.display(),
        w.figures
    );
    Ok(())
}

fn sweep_config(sweep: &Path, run: u64) -> Result<(), String> {
    let plan = oaca_sweep::Plan::load(sweep).map_err(|e| e.to_string())?;
    if run >= plan.runs() {
        return Err(format!(
            "--run: the sweep has runs 0 to {}, not {run}",
            plan.runs().saturating_sub(1)
        ));
    }
    print!("{}", plan.config(run).map_err(|e| e.to_string())?);
    Ok(())
}

fn sweep_merge(out: &Path, dirs: &[PathBuf]) -> Result<(), String> {
    let o = oaca_sweep::merge(out, dirs).map_err(|e| e.to_string())?;
    say!(
        "merged {} shards: {} runs, {} stopped; wrote {} (results.parquet, results.csv)",
        dirs.len(),
        o.runs,
        o.stopped,
        o.dir.display()
    );
    Ok(())
}

/// A sweep's progress: a bar on a terminal, else a line every few seconds.
struct SweepProgress {
    name: String,
    bar: Option<indicatif::ProgressBar>,
    /// Runs to do, runs done, the start and the last line's time.
    plain: std::sync::Mutex<(u64, u64, std::time::Instant, std::time::Instant)>,
}

impl SweepProgress {
    const EVERY: std::time::Duration = std::time::Duration::from_secs(5);

    fn new(name: &str) -> Self {
        use std::io::IsTerminal;
        let now = std::time::Instant::now();
        Self {
            name: name.to_string(),
            bar: std::io::stderr().is_terminal().then(|| {
                let bar = indicatif::ProgressBar::new(0);
                bar.set_style(
                    indicatif::ProgressStyle::with_template(
                        "{bar:40} {pos}/{len} runs, {per_sec}, {eta} left",
                    )
                    .expect("a valid template"),
                );
                bar
            }),
            plain: std::sync::Mutex::new((0, 0, now, now)),
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

impl oaca_sweep::Progress for SweepProgress {
    fn checking(&self, runs: u64) {
        // Checking takes a while only for many runs.
        if runs >= 100_000 {
            eprintln!("sweep {}: checking {runs} runs", self.name);
        }
    }

    fn started(&self, runs: u64, done: u64) {
        if let Some(bar) = &self.bar {
            bar.set_length(runs);
            bar.set_position(done);
            bar.reset_eta();
        }
        let mut p = self.plain.lock().expect("progress");
        let now = std::time::Instant::now();
        *p = (runs - done, 0, now, now);
        if done > 0 {
            eprintln!(
                "sweep {}: {done} of {runs} runs were done before",
                self.name
            );
        }
    }

    fn run_finished(&self) {
        if let Some(bar) = &self.bar {
            bar.inc(1);
            return;
        }
        let mut p = self.plain.lock().expect("progress");
        p.1 += 1;
        let (todo, done, start, last) = *p;
        if last.elapsed() >= Self::EVERY {
            p.3 = std::time::Instant::now();
            let rate = done as f64 / start.elapsed().as_secs_f64();
            eprintln!(
                "sweep {}: {done}/{todo} runs, {rate:.0} runs/s, about {:.0} s left",
                self.name,
                (todo - done) as f64 / rate
            );
        }
    }
}

fn dynamics(args: &DynamicsArgs) -> Result<(), String> {
    let mut robot = arm(&args.robot, &args.urdf, &args.gravity)?.model();
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let mut emit = |query: &Query, robot: &mut dyn Robot| -> Result<(), String> {
        let a = answer(robot, query).map_err(|e| e.to_string())?;
        writeln!(
            out,
            "{}",
            serde_json::to_string(&a).expect("an answer serialises")
        )
        .map_err(|e| e.to_string())
    };
    match &args.batch {
        Some(path) => {
            let file = std::fs::File::open(path)
                .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
            for (i, line) in std::io::BufReader::new(file).lines().enumerate() {
                let line = line.map_err(|e| format!("{} line {}: {e}", path.display(), i + 1))?;
                if line.trim().is_empty() {
                    continue;
                }
                let query: Query = serde_json::from_str(&line)
                    .map_err(|e| format!("{} line {}: {e}", path.display(), i + 1))?;
                emit(&query, robot.as_mut())
                    .map_err(|e| format!("{} line {}: {e}", path.display(), i + 1))?;
            }
            Ok(())
        }
        None => {
            let list = |flag: &str, v: &Option<String>| {
                parse_list(flag, v.as_deref().unwrap_or_default()).map_err(|e| e.to_string())
            };
            let query = Query {
                q: list("--q", &args.q)?,
                v: list("--v", &args.v)?,
                a: list("--a", &args.a)?,
                tau: args
                    .tau
                    .as_ref()
                    .map(|t| parse_list("--tau", t))
                    .transpose()
                    .map_err(|e| e.to_string())?,
            };
            emit(&query, robot.as_mut())
        }
    }
}

/// The robot `--robot`/`--urdf`/`--gravity` name, loaded as a config's `[robot]` is;
/// errors name the flag.
fn arm(
    robot: &str,
    urdf: &Option<PathBuf>,
    gravity: &Option<String>,
) -> Result<LoadedRobot, String> {
    LoadedRobot::load(&robot_config(robot, urdf, gravity)?).map_err(flag_error)
}

/// A config error of a robot given by flags, naming the flag.
fn flag_error(e: oaca_lab::config::ConfigError) -> String {
    match e.path.split_first() {
        Some((oaca_lab::error::Key::Name(table), key)) if table == "robot" => {
            format!("--{key} {}", e.kind)
        }
        _ => e.to_string(),
    }
}

/// The `[robot]` that `--robot`/`--urdf`/`--gravity` name.
fn robot_config(
    robot: &str,
    urdf: &Option<PathBuf>,
    gravity: &Option<String>,
) -> Result<RobotConfig, String> {
    if urdf.is_none() && robot != "two-link" {
        return Err(format!(
            "--robot: unknown robot {robot:?} (known: two-link)"
        ));
    }
    let gravity = gravity
        .as_ref()
        .map(|g| parse_list("--gravity", g))
        .transpose()
        .map_err(|e| e.to_string())?;
    if gravity
        .as_ref()
        .is_some_and(|g| g.len() != 3 || g.iter().any(|v| !v.is_finite()))
    {
        return Err("--gravity needs three finite numbers GX,GY,GZ".into());
    }
    Ok(RobotConfig {
        urdf: urdf.clone(),
        gravity,
        ..RobotConfig::default()
    })
}

/// The most periods `oaca axis` runs.
const MAX_AXIS_PERIODS: u64 = 10_000_000;

fn axis(args: &AxisArgs) -> Result<(), String> {
    for (flag, value) in [("--e0", args.e0), ("--de0", args.de0)] {
        if !value.is_finite() {
            return Err(format!("{flag} must be finite, not {value}"));
        }
    }
    if args.periods > MAX_AXIS_PERIODS {
        return Err(format!(
            "--periods {} is above the limit of {MAX_AXIS_PERIODS}",
            args.periods
        ));
    }
    let flag = |e: oaca_control::ParamError| {
        format!("--{} {}", e.param.name().replace('_', "-"), e.reason)
    };
    let law = OacaParams {
        accel_bound: args.accel_bound.unwrap_or(f64::INFINITY),
        position_tolerance: args.position_tolerance,
        margin: args.margin,
        ..OacaParams::new(args.alpha, args.period)
    }
    .build()
    .map_err(flag)?;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut f = ryu::Buffer::new();
    let mut g = ryu::Buffer::new();
    let mut written = writeln!(out, "k,t,e,de,dde,law").and_then(|()| {
        oaca_verify::axis::simulate(
            StatefulOaca::new(law),
            args.e0,
            args.de0,
            args.periods,
            |s| {
                write!(out, "{},{},", s.k, f.format(s.t))?;
                write!(out, "{},", g.format(s.e))?;
                write!(out, "{},", f.format(s.de))?;
                writeln!(out, "{},{}", g.format(s.dde), s.law.name())
            },
        )
    });
    written = written.and_then(|()| out.flush());
    match written {
        // A reader that stops early (`| head`) is not an error.
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(format!("writing: {e}")),
        _ => Ok(()),
    }
}

fn verify_margin(starts: usize, seed: u64) -> Result<(), String> {
    if starts == 0 {
        return Err("--starts must be at least 1".into());
    }
    let rows = oaca_verify::margin::study(starts, seed);
    say!("oaca verify margin: {starts} starts per row, seed {seed}; a plant that realises (1 - rho) of the command");
    say!("  worst crossing / e0 over all starts and over those the margin can plan, and delta / e0 = 2 rho A h^2 / e0 where the margin covers rho");
    say!("  last column: over starts of any bound and rate the margin can plan, the worst crossing / delta");
    say!(
        "  {:>7} {:>6} {:>6} {:>12} {:>12} {:>12} {:>10}",
        "alpha h",
        "margin",
        "rho",
        "all",
        "planned",
        "delta",
        "any / delta"
    );
    for r in &rows {
        say!(
            "  {:>7} {:>6} {:>6} {:>12.3e} {:>12.3e} {:>12} {:>10}{}",
            r.alpha_period,
            r.margin,
            r.shortfall,
            r.worst,
            r.worst_planned,
            r.allowed.map(|a| format!("{a:.3e}")).unwrap_or("-".into()),
            r.worst_share_any
                .map(|s| format!("{s:.3}"))
                .unwrap_or("-".into()),
            if r.within() { "" } else { "  OVER" }
        );
    }
    let over = rows.iter().filter(|r| !r.within()).count();
    if over == 0 {
        say!("every row the margin covers is within delta");
        Ok(())
    } else {
        Err(format!("{over} rows over delta"))
    }
}

fn verify_axis(campaign: Campaign) -> Result<(), String> {
    if campaign.cases == 0 && campaign.runs == 0 {
        return Err("--cases and --runs are both 0: nothing to check".into());
    }
    let start = std::time::Instant::now();
    // The runs come twice: alone, and with a joint range and a speed limit.
    let bar = indicatif::ProgressBar::new(campaign.cases + 2 * campaign.runs);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} cases and runs, {eta} left")
            .expect("a valid template"),
    );
    let report = oaca_verify::campaign::run(campaign, &|n| bar.inc(n));
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    say!(
        "oaca verify axis: {} cases, {} runs and {} runs with joint limits, seed {}, {} threads, {seconds:.1} s",
        campaign.cases,
        campaign.runs,
        campaign.runs,
        campaign.seed,
        rayon::current_num_threads(),
    );
    say_raw!("{report}");
    match report.violations() {
        0 => {
            say!("0 violations");
            Ok(())
        }
        n => Err(format!("{n} violations of the guarantee")),
    }
}

fn verify_arm(args: &VerifyArmArgs) -> Result<(), String> {
    use oaca_verify::arm::{campaign, ArmRobot, Bounds, Start};
    if args.runs == 0 {
        return Err("--runs must be positive".into());
    }
    let robot = match arm(&args.robot, &args.urdf, &None)? {
        LoadedRobot::TwoLink(_) => ArmRobot::TwoLink,
        LoadedRobot::Urdf(r) => ArmRobot::Urdf(Box::new(r.model().clone())),
    };
    let name = args
        .urdf
        .as_ref()
        .map_or(args.robot.clone(), |p| p.display().to_string());
    let bar = indicatif::ProgressBar::new(args.runs);
    let report = campaign(&robot, args.runs, args.seed, &|n| bar.inc(n));
    bar.finish_and_clear();
    let bounds = |b: Bounds| {
        format!(
            "crossing ≤ max({:e} |e_s|, {:e} rad), growth ≤ max({:e} |e_s|, {:e} rad)",
            b.crossing.0, b.crossing.1, b.growth.0, b.growth.1
        )
    };
    say!(
        "oaca verify arm {name}: {} runs, seed {}, {:.1} s\n  stated: {}\n  goal:   {}",
        report.runs,
        args.seed,
        report.seconds,
        bounds(Bounds::STATED),
        bounds(Bounds::GOAL)
    );
    say!(
        "  {:<11} {:>9} {:>6} {:>24} {:>24} {:>9} {:>7}  worst joint",
        "start",
        "alpha",
        "runs",
        "worst crossing",
        "worst growth",
        "over goal",
        "stated"
    );
    for row in &report.rows {
        let kind = match row.start {
            Start::InRegion => "in-region",
            Start::StepAhead => "step-ahead",
        };
        say!(
            "  {kind:<11} {:>4}-{:<4} {:>6} {:>9.2e} rad {:>9.2e} e_s {:>9.2e} rad {:>9.2e} e_s {:>9} {:>7}  {}",
            row.alpha.0,
            row.alpha.1,
            row.runs,
            row.crossing.0,
            row.crossing.1,
            row.growth.0,
            row.growth.1,
            row.over_goal,
            row.over_stated,
            report.joint_names[row.joint]
        );
    }
    match report.first_over {
        None => {
            say!("0 runs over the stated bounds");
            Ok(())
        }
        Some((case, outcome)) => Err(format!(
            "{} runs over the stated bounds; the first: {outcome:?} for {case:?}",
            report.rows.iter().map(|r| r.over_stated).sum::<u64>()
        )),
    }
}

fn bench_sweep(sweep: &Path, jobs: Option<u16>, rounds: u16) -> Result<(), String> {
    let plan = oaca_sweep::Plan::load(sweep).map_err(|e| e.to_string())?;
    let jobs = jobs.map_or_else(rayon::current_num_threads, usize::from);
    let tmp = tempfile::tempdir().map_err(|e| format!("a temporary directory: {e}"))?;
    say!(
        "{}: {} runs, 1 worker and {jobs}, {rounds} rounds each",
        sweep.display(),
        plan.runs()
    );
    let mut best = [0.0_f64; 2];
    for round in 1..=rounds {
        for (k, j) in [1, jobs].into_iter().enumerate() {
            let opts = oaca_sweep::Options {
                out: tmp.path().join(j.to_string()),
                jobs: Some(j),
                shard: None,
                restart: true,
            };
            let o = oaca_sweep::run(&plan, &opts, &()).map_err(|e| e.to_string())?;
            let rate = o.runs as f64 / o.seconds;
            best[k] = best[k].max(rate);
            say!(
                "round {round}, {j} worker(s): {:.2} s, {rate:.0} runs/s, {} stopped",
                o.seconds,
                o.stopped
            );
        }
    }
    let speedup = best[1] / best[0];
    say!(
        "fastest: {:.0} runs/s with 1 worker, {:.0} with {jobs}: speed-up {speedup:.2}x",
        best[0],
        best[1]
    );
    say!(
        "{}",
        serde_json::json!({"runs": plan.runs(), "jobs": jobs, "runs_per_s_1": best[0], "runs_per_s_jobs": best[1], "speedup": speedup})
    );
    Ok(())
}

fn bench_dynamics(urdf: &Path, calls: usize, rounds: usize) -> Result<(), String> {
    use oaca_dynamics::timing::DEFAULT_STATES as STATES;
    if calls == 0 || rounds == 0 {
        return Err("--calls and --rounds must be positive".into());
    }
    let model =
        Model::from_urdf_file(urdf).map_err(|e| format!("--urdf {}: {e}", urdf.display()))?;
    say!(
        "{}: nv = {}, {calls} calls per round over {STATES} random states, median of {rounds} rounds",
        urdf.display(),
        model.nv()
    );
    let r = oaca_dynamics::timing::bench(&model, calls, rounds, STATES);
    say!("rnea {:>8.3} us/call", r.rnea_us);
    say!("crba {:>8.3} us/call (full symmetric matrix)", r.crba_us);
    say!("aba  {:>8.3} us/call", r.aba_us);
    say!(
        "{}",
        serde_json::json!({"rnea_us": r.rnea_us, "crba_us": r.crba_us, "aba_us": r.aba_us})
    );
    Ok(())
}

fn bench_control(args: &BenchControlArgs) -> Result<(), String> {
    use oaca_lab::timing::{bench, ALPHA, PERIOD, RUN_DURATION};
    if args.calls == 0 || args.runs == 0 || args.rounds == 0 {
        return Err("--calls, --runs and --rounds must be positive".into());
    }
    let config = robot_config(&args.robot, &args.urdf, &None)?;
    let dof = LoadedRobot::load(&config)
        .map_err(flag_error)?
        .model()
        .dof();
    let name = args
        .urdf
        .as_ref()
        .map_or(args.robot.clone(), |p| p.display().to_string());
    let r = bench(&config, args.limits, args.calls, args.runs, args.rounds).map_err(flag_error)?;
    let limits = match (args.limits, r.limits) {
        (false, _) => "no limits",
        (true, true) => "the URDF's limits (ComputedTorque::with_limits)",
        (true, false) => "no limits (the robot has none)",
    };
    say!(
        "{name}: {dof} joints, joint-space OACA alpha = {ALPHA}, h = {} ms, {limits}; {} calls per round, median of {} rounds",
        PERIOD * 1e3,
        args.calls,
        args.rounds
    );
    say!("controller update          {:>8.3} us", r.controller_us);
    say!(
        "plant, {} RK4 substep{}      {:>8.3} us (the default)",
        r.substeps,
        if r.substeps == 1 { " " } else { "s" },
        r.plant_us
    );
    say!("period (update + plant)    {:>8.3} us", r.period_us);
    say!(
        "whole {RUN_DURATION} s run, per period {:>8.3} us (Setup::run: reference, record, limit watch, metrics; {} runs per round)",
        r.run_period_us,
        args.runs
    );
    say!(
        "{}",
        serde_json::json!({
            "controller_us": r.controller_us,
            "plant_us": r.plant_us,
            "period_us": r.period_us,
            "substeps": r.substeps,
        })
    );
    Ok(())
}
