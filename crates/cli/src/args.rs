//! The command line: every command's flags, and the flag groups they share.

use clap::{Parser, Subcommand, ValueEnum};
use oaca_lab::config::{RobotConfig, RobotModel};
use oaca_lab::error::{ConfigError, ConfigErrorKind, Key};
use oaca_lab::robot::LoadedRobot;
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "oaca",
    version,
    about = "Overshoot-avoiding control for rigid robots: the paper's experiments, single runs and dynamics queries"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Run every experiment of the article: Table III, Figs. 4-11 and a report.
    Paper(PaperArgs),
    /// Run one experiment described by a TOML file (see examples/).
    Run(RunArgs),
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

#[derive(clap::Args)]
pub struct PaperArgs {
    /// Output directory.
    #[arg(long, default_value = "results/paper")]
    pub out: PathBuf,
}

#[derive(clap::Args)]
pub struct RunArgs {
    pub config: PathBuf,
    /// Output directory (default: the config's `output`, else results/<name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The robot a command runs: `--robot` or `--urdf`, as a config's `[robot]` names it.
#[derive(clap::Args)]
pub struct RobotArgs {
    /// A built-in robot: two-link (the paper's arm).
    #[arg(
        long,
        value_enum,
        default_value_t = BuiltIn::TwoLink,
        hide_possible_values = true,
        conflicts_with = "urdf"
    )]
    pub robot: BuiltIn,
    /// A URDF robot instead: joints in depth-first order, gravity (0, 0, -9.81) by default.
    #[arg(long)]
    pub urdf: Option<PathBuf>,
}

/// The robots built into oaca.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BuiltIn {
    TwoLink,
}

impl RobotArgs {
    /// The `[robot]` these flags name, with `--gravity` where the command has it.
    pub fn config(&self, gravity: Option<Gravity>) -> RobotConfig {
        RobotConfig {
            model: match (&self.urdf, self.robot) {
                (Some(_), _) => None,
                (None, BuiltIn::TwoLink) => Some(RobotModel::TwoLink),
            },
            urdf: self.urdf.clone(),
            gravity: gravity.map(|Gravity(g)| g.to_vec()),
            ..RobotConfig::default()
        }
    }

    /// The robot, loaded as a config's `[robot]` is; an error names the flag.
    pub fn load(&self, gravity: Option<Gravity>) -> anyhow::Result<LoadedRobot> {
        LoadedRobot::load(&self.config(gravity)).map_err(robot_flag_error)
    }

    /// The robot as the output names it: the URDF's path, else the built-in's name.
    pub fn name(&self) -> String {
        match (&self.urdf, self.robot) {
            (Some(path), _) => path.display().to_string(),
            (None, BuiltIn::TwoLink) => "two-link".into(),
        }
    }
}

/// An error of the `[robot]` that [`RobotArgs`] built, worded with the flag that set its
/// key (`robot.urdf` is `--urdf`, `robot.gravity` is `--gravity`); any other as it is.
pub fn robot_flag_error(e: ConfigError) -> anyhow::Error {
    let flag = match e.path.split_first() {
        Some((Key::Name(table), key)) if table == "robot" => match key.keys() {
            [Key::Name(name), ..] if name == "urdf" => Some("--urdf"),
            [Key::Name(name), ..] if name == "gravity" => Some("--gravity"),
            _ => None,
        },
        _ => None,
    };
    match flag {
        Some(flag) => FlagError { flag, kind: e.kind }.into(),
        None => e.into(),
    }
}

/// A bad value a flag gave: the flag, then what is wrong (`--urdf x.urdf: cannot read ...`).
#[derive(Debug)]
pub struct FlagError {
    pub flag: &'static str,
    pub kind: ConfigErrorKind,
}

impl std::fmt::Display for FlagError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {}", self.flag, self.kind)
    }
}

impl std::error::Error for FlagError {}

#[derive(clap::Args)]
pub struct DynamicsArgs {
    #[command(flatten)]
    pub robot: RobotArgs,
    /// Joint positions, comma-separated.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "batch")]
    pub q: Option<Numbers>,
    /// Joint velocities.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "batch")]
    pub v: Option<Numbers>,
    /// Joint accelerations.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "batch")]
    pub a: Option<Numbers>,
    /// Joint torques: adds forward dynamics (`qdd`).
    #[arg(long, allow_hyphen_values = true)]
    pub tau: Option<Numbers>,
    /// Gravity vector GX,GY,GZ (m/s²). The two-link arm takes only (0, -g, 0).
    #[arg(long, allow_hyphen_values = true)]
    pub gravity: Option<Gravity>,
    /// One JSON object {"q":[..],"v":[..],"a":[..],"tau":[..]} per line; one answer per line.
    #[arg(long, conflicts_with_all = ["q", "v", "a", "tau"])]
    pub batch: Option<PathBuf>,
}

/// A comma-separated list of numbers (`0.3, -1.2`), as a flag gives it.
#[derive(Clone, Debug, PartialEq)]
pub struct Numbers(pub Vec<f64>);

impl std::str::FromStr for Numbers {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        text.split(',')
            .map(|s| {
                let s = s.trim();
                s.parse().map_err(|_| format!("{s:?} is not a number"))
            })
            .collect::<Result<_, _>>()
            .map(Numbers)
    }
}

/// A gravity vector GX,GY,GZ (m/s²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gravity(pub [f64; 3]);

impl std::str::FromStr for Gravity {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        let Numbers(g) = text.parse()?;
        match <[f64; 3]>::try_from(g) {
            Ok(g) if g.iter().all(|v| v.is_finite()) => Ok(Gravity(g)),
            _ => Err("needs three finite numbers GX,GY,GZ".into()),
        }
    }
}

#[derive(clap::Args)]
pub struct AxisArgs {
    /// Critically damped gain α (1/s).
    #[arg(long, allow_hyphen_values = true)]
    pub alpha: f64,
    /// Control period h (s); α h must be at most 1.
    #[arg(long, allow_hyphen_values = true)]
    pub period: f64,
    /// Bound on |ë| (units/s²); none by default.
    #[arg(long, allow_hyphen_values = true)]
    pub accel_bound: Option<f64>,
    /// Arrival box: |e| ≤ T and |ė| ≤ α T count as arrived (PD applies).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub position_tolerance: f64,
    /// Share of the braking bound held back for model error (0 to 0.5).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub margin: f64,
    /// Bound on an acceleration error the stops are planned for (below (1 − margin) times
    /// the bound); the run itself has none.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub disturbance: f64,
    /// Initial error.
    #[arg(long, allow_hyphen_values = true)]
    pub e0: f64,
    /// Initial error rate.
    #[arg(long, allow_hyphen_values = true)]
    pub de0: f64,
    /// Periods to run (at most 10⁷). Prints N + 1 rows: the samples k = 0..N, each with the
    /// error acceleration held from it (the last is the command the law would hold next).
    #[arg(long, default_value_t = 10_000)]
    pub periods: u64,
}

#[derive(Subcommand)]
pub enum VerifyCommand {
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
        /// The law planned for a bounded disturbance, against adversaries that choose it
        /// within its bound (docs/guarantee.md §12), instead of the exact plant.
        #[arg(long)]
        disturbance: bool,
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
pub struct VerifyArmArgs {
    #[command(flatten)]
    pub robot: RobotArgs,
    #[arg(long)]
    pub runs: u64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Plan every joint's stop for this acceleration error (rad/s²; docs/guarantee.md §12).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub disturbance: f64,
    /// Plan every joint's stop for the arm's floor too, from the state
    /// (`[controller] plan_floor`; docs/guarantee.md §10.1).
    #[arg(long)]
    pub plan_floor: bool,
}

#[derive(Subcommand)]
pub enum BenchCommand {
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
pub struct BenchControlArgs {
    #[command(flatten)]
    pub robot: RobotArgs,
    /// Keep the URDF's torque, position and velocity limits in the controller
    /// (`ComputedTorque::with_limits`) and the plant; the two-link arm has none.
    #[arg(long)]
    pub limits: bool,
    /// Calls per round.
    #[arg(long, default_value_t = 20_000)]
    pub calls: usize,
    /// Whole runs per round.
    #[arg(long, default_value_t = 4)]
    pub runs: usize,
    #[arg(long, default_value_t = 5)]
    pub rounds: usize,
}

#[derive(Subcommand)]
pub enum SweepCommand {
    /// Run a sweep (or one shard of it) into DIR/results.parquet and DIR/results.csv,
    /// continuing the work a killed run left there.
    Run(SweepRunArgs),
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
pub struct SweepRunArgs {
    pub sweep: PathBuf,
    /// Output directory (default: results/<name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Run only the runs with run % N == K - 1 (K from 1), for a cluster's array job.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<oaca_sweep::Shard>,
    /// Discard the earlier work in the output directory first.
    #[arg(long)]
    pub restart: bool,
    /// Then write the report, as `oaca sweep report` does.
    #[arg(long)]
    pub report: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_and_gravity_parse_or_say_why() {
        assert_eq!("0.3, -1.2".parse(), Ok(Numbers(vec![0.3, -1.2])));
        assert_eq!(
            "1,x".parse::<Numbers>(),
            Err("\"x\" is not a number".into())
        );
        assert!("".parse::<Numbers>().is_err());
        assert_eq!("0,0,-9.81".parse(), Ok(Gravity([0.0, 0.0, -9.81])));
        for bad in ["1,0", "1,nan,0", "0,0,0,0"] {
            assert_eq!(
                bad.parse::<Gravity>(),
                Err("needs three finite numbers GX,GY,GZ".into())
            );
        }
    }

    #[test]
    fn robot_errors_name_their_flag_by_key() {
        let says = |path: &str| robot_flag_error(ConfigError::new(path, "why")).to_string();
        assert_eq!(says("robot.urdf"), "--urdf why");
        assert_eq!(says("robot.gravity[1]"), "--gravity why");
        // Keys no flag sets stay as the config names them.
        assert_eq!(says("robot.tool"), "robot.tool: why");
        assert_eq!(says("urdf"), "urdf: why");
    }
}
