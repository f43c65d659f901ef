//! The hopsim command line: parse, call the library, print. No physics here.

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use hopsim::montecarlo as mc;
use hopsim::output;
use hopsim::scene::{Override, Scene, Sweep};
use hopsim::study;
use hopsim::{Model, RunOutput};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Internally-actuated hopping rovers on low-gravity bodies: the paper's analytic and stride
/// models and a rapier engine model, from RON scene files.
#[derive(Parser)]
#[command(name = "hopsim", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one model on a scene and print its hop summary.
    Run {
        #[command(flatten)]
        scene: SceneArgs,
        /// Model: analytic, reduced or engine.
        #[arg(long, default_value = "reduced")]
        model: Model,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// Write summary.json, events.csv, trajectory.csv (and trajectory.svg) here.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The flywheel speed for a hop of a given distance (Eq 30, or numerically); on a
    /// MonteCarlo study file, the aim that maximizes P(target-from ≤ rest ≤ target-to).
    Plan {
        #[command(flatten)]
        scene: SceneArgs,
        /// m, hop distance back to launch height (scene files).
        #[arg(
            long,
            required_unless_present = "target_from",
            allow_negative_numbers = true
        )]
        distance: Option<f64>,
        #[command(flatten)]
        aim: AimArgs,
        /// Model: analytic (Eq 30), reduced or engine (root finding on the model).
        #[arg(long, default_value = "analytic")]
        model: Model,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Hop, self-right and tumble in the engine from the scene's start to a goal.
    Traverse {
        #[command(flatten)]
        scene: SceneArgs,
        /// m, the goal's x for the centre of mass (world axis, as environment.start_x).
        #[arg(long, allow_negative_numbers = true)]
        goal: f64,
        /// m, how near counts as reached (default: one spike pitch, 2 l sin α).
        #[arg(long, allow_negative_numbers = true)]
        tolerance: Option<f64>,
        /// The most hops tried.
        #[arg(long, default_value_t = 10)]
        max_hops: usize,
        /// How each hop is aimed: predicted (the plan's own engine run foresees the rest),
        /// ballistic (first touchdown at the goal), dispersion (first touchdown short by the
        /// measured travel after it: --travel-ratio).
        #[arg(long, default_value = "predicted", value_parser = ["predicted", "ballistic", "dispersion"])]
        aim: String,
        /// With --aim dispersion: r, the median travel after first touchdown per metre of
        /// ballistic range, as a landing Monte Carlo measures it (> −1).
        #[arg(long, allow_negative_numbers = true)]
        travel_ratio: Option<f64>,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// Write summary.json, trajectory.csv and trajectory.svg here.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run a sweep file: results.csv and the SVG plots it asks for.
    Sweep {
        /// The sweep file (RON).
        sweep: PathBuf,
        /// Output folder (default: out/<sweep file name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        jobs: Option<usize>,
    },
    /// Run the analytic, reduced and engine models side by side.
    Compare {
        #[command(flatten)]
        scene: SceneArgs,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// Write comparison.json and the engine's trajectory here.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run a MonteCarlo study: samples.csv, statistics.json, plots, manifest.json.
    Montecarlo {
        /// The study file (RON, `MonteCarlo(...)`).
        study: PathBuf,
        #[command(flatten)]
        run: McArgs,
        #[command(flatten)]
        mode: McMode,
        /// Output folder (default: out/<study name>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Merge the folders of a sharded study into the outputs of the unsharded run.
    Merge {
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// The shards' output folders, one per shard.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
    },
    /// Validate a scene and exit.
    Check {
        #[command(flatten)]
        scene: SceneArgs,
    },
    /// Drop the engine's rover onto the scene's ground at start_x and print its rebound: the
    /// whole-body coefficient of restitution at that speed and attitude.
    Drop {
        #[command(flatten)]
        scene: SceneArgs,
        /// m/s, the centre of mass's speed at the first contact.
        #[arg(long)]
        speed: f64,
        /// degrees, its direction from straight down, > 0 towards +x.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        impact_angle: f64,
        /// degrees, the body's rotation from its upright attitude.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        attitude: f64,
        /// Print one JSON object instead of a line.
        #[arg(long)]
        json: bool,
    },
    /// Fit scene fields (K, the damping or e, μ) to measured drops by least squares.
    Calibrate {
        #[command(flatten)]
        scene: SceneArgs,
        /// CSV of measured drops: speed_mps, impact_angle_deg, attitude_deg,
        /// rebound_speed_mps, rebound_angle_deg.
        #[arg(long)]
        drops: PathBuf,
        /// A field to fit and its first guess: PATH=VALUE (repeatable).
        #[arg(long = "fit", value_name = "PATH=VALUE", required = true)]
        fit: Vec<String>,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Args)]
struct SceneArgs {
    /// The scene file (RON).
    scene: PathBuf,
    /// Override a scene field: PATH=RON, e.g. environment.slope_deg=15 (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
}

/// Options of a Monte Carlo run, shared by `montecarlo` and `plan STUDY`.
#[derive(Args)]
struct McArgs {
    /// Replace the study's number of samples.
    #[arg(long)]
    samples: Option<usize>,
    /// Replace the study's seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Override a base-scene field after the study's `set`: PATH=RON (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
}

/// How `montecarlo` runs its study: a shard, a resume, stopping at a failure, or one sample.
#[derive(Args)]
struct McMode {
    /// Run only shard K of N (a contiguous block of samples), e.g. 2/8.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    shard: Option<(usize, usize)>,
    /// Keep the samples journalled in --out and run only the missing ones.
    #[arg(long)]
    resume: bool,
    /// Stop at the first failed sample (exit 1; the finished samples stay journalled
    /// for --resume).
    #[arg(long, conflicts_with = "rerun")]
    fail_fast: bool,
    /// Run sample N alone (0-based, as in samples.csv) with all of a single run's outputs
    /// (summary, events, trajectory, replay) in --out (default: out/<study name>-sample-N).
    #[arg(long, value_name = "N", conflicts_with_all = ["shard", "resume"])]
    rerun: Option<usize>,
}

/// `plan STUDY`: the region to land in.
#[derive(Args)]
struct AimArgs {
    /// Lower bound of the region (study files), in the key's unit.
    #[arg(long, requires = "target_to")]
    target_from: Option<f64>,
    /// Upper bound of the region.
    #[arg(long)]
    target_to: Option<f64>,
    /// The summary key (default: the study's first target's, else rest_x_m / range_flat_m).
    #[arg(long)]
    key: Option<String>,
    /// Candidate aims in the coarse search (as many again refine it).
    #[arg(long, default_value_t = 9)]
    candidates: usize,
    /// Replace the study's number of samples per candidate.
    #[arg(long)]
    samples: Option<usize>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    jobs: Option<usize>,
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("`{s}`: expected K/N with 1 ≤ K ≤ N, e.g. 2/8");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if k >= 1 && k <= n {
        Ok((k, n))
    } else {
        Err(bad())
    }
}

fn parse_overrides(set: &[String]) -> Result<Vec<Override>> {
    Ok(set
        .iter()
        .map(|s| Override::parse(s))
        .collect::<Result<Vec<_>, _>>()?)
}

/// Set by Ctrl-C: a Monte Carlo run starts no new sample and keeps the finished ones.
static CANCEL: AtomicBool = AtomicBool::new(false);
/// Whether the running command stops by itself on [`CANCEL`]; otherwise Ctrl-C exits at once.
static GRACEFUL: AtomicBool = AtomicBool::new(false);

/// A progress bar on stderr with samples/s and ETA (drawn only on a terminal).
fn sample_bar() -> ProgressBar {
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(
        "{bar:40} {pos}/{len} samples  {per_sec}  {elapsed_precise} (eta {eta})",
    ) {
        bar.set_style(style);
    }
    bar
}

fn on_progress(bar: &ProgressBar) -> impl Fn(usize, usize) + '_ {
    move |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    }
}

fn is_study(path: &Path) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .is_some_and(|t| mc::top_level_name(&t) == Some("MonteCarlo"))
}

fn montecarlo(study: PathBuf, run: McArgs, mode: McMode, out: Option<PathBuf>) -> Result<()> {
    let study = mc::Study::load(&study, &parse_overrides(&run.set)?)?;
    let opts = mc::McOptions {
        samples: run.samples,
        seed: run.seed,
        jobs: run.jobs,
        shard: mode.shard,
        resume: mode.resume,
        fail_fast: mode.fail_fast,
    };
    if let Some(index) = mode.rerun {
        let (scene, output) = mc::rerun_sample(&study, &opts, index)?;
        let dir = out.unwrap_or_else(|| {
            Path::new("out").join(format!("{}-sample-{index}", study.file.name))
        });
        write_run(&dir, &scene, &output)?;
        return print(&output::text::summary_text(&output.summary)?);
    }
    let dir = out.unwrap_or_else(|| Path::new("out").join(&study.file.name));
    GRACEFUL.store(true, Ordering::Relaxed);
    let bar = sample_bar();
    let result = mc::run_montecarlo(&study, &opts, Some(&dir), &on_progress(&bar), &CANCEL);
    bar.finish_and_clear();
    study_text(&result?)
}

/// A finished study's table and files; an error when too many of its samples failed.
fn study_text(output: &mc::McOutput) -> Result<()> {
    let mut text = mc::table(&output.statistics);
    for path in &output.files {
        text.push_str(&format!("wrote {}\n", path.display()));
    }
    print(&text)?;
    match output.study_failure() {
        Some(why) => anyhow::bail!("{why}"),
        None => Ok(()),
    }
}

fn plan_study(path: &Path, set: &[String], aim: AimArgs, json: bool) -> Result<()> {
    let study = mc::Study::load(path, &parse_overrides(set)?)?;
    let (Some(from), Some(to)) = (aim.target_from, aim.target_to) else {
        anyhow::bail!("plan on a MonteCarlo study needs --target-from A --target-to B");
    };
    let opts = mc::McOptions {
        samples: aim.samples,
        jobs: aim.jobs,
        ..Default::default()
    };
    GRACEFUL.store(true, Ordering::Relaxed);
    let bar = sample_bar();
    let result = mc::plan_aim(
        &study,
        aim.key.as_deref(),
        (from, to),
        &opts,
        aim.candidates,
        &on_progress(&bar),
        &CANCEL,
    );
    bar.finish_and_clear();
    let plan = result?;
    if json {
        return print(&(serde_json::to_string_pretty(&plan)? + "\n"));
    }
    let fmt = output::text::fmt_value;
    let ci = |c: &mc::Candidate| {
        c.ci95
            .map(|[a, b]| format!("[{}, {}]", fmt(a), fmt(b)))
            .unwrap_or_default()
    };
    let mut text = format!(
        "{:>12} {:>9} {:>12} {:>20}\n",
        "aim [rpm]", "hits", "P", "Wilson 95 %"
    );
    for c in &plan.candidates {
        text.push_str(&format!(
            "{:>12} {:>4}/{:<4} {:>12} {:>20}\n",
            fmt(c.flywheel_rpm),
            c.hits,
            c.n,
            fmt(c.probability),
            ci(c)
        ));
    }
    let b = &plan.best;
    text.push_str(&format!(
        "aim maneuver.flywheel_rpm at {} rpm: P({} ≤ {} ≤ {}) = {} ({}/{}), Wilson 95 % {}\n",
        fmt(b.flywheel_rpm),
        fmt(from),
        plan.key,
        fmt(to),
        fmt(b.probability),
        b.hits,
        b.n,
        ci(b)
    ));
    print(&text)
}

impl SceneArgs {
    fn load(&self) -> Result<Scene> {
        let overrides = self
            .set
            .iter()
            .map(|s| Override::parse(s))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Scene::load(&self.scene, &overrides)?)
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Ctrl-C, SIGTERM or SIGHUP: no staging folder of a half-written output outlives the
    // process. A study stops starting samples at the first signal (its finished ones are
    // journalled) and exits at the second; any other command exits at once.
    let _ = ctrlc::set_handler(|| {
        output::remove_staging();
        if !GRACEFUL.load(Ordering::Relaxed) || CANCEL.swap(true, Ordering::Relaxed) {
            eprintln!("interrupted");
            std::process::exit(130);
        }
    });
    match execute(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if is_broken_pipe(&e) {
                return ExitCode::SUCCESS;
            }
            eprintln!("error: {}", error_text(&e));
            // A study stopped by Ctrl-C exits as an interrupted command does.
            let interrupted = e
                .downcast_ref::<mc::Error>()
                .is_some_and(|e| matches!(e, mc::Error::Interrupted { .. }));
            if interrupted {
                ExitCode::from(130)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

/// The error and its causes joined by `: `, each cause once: a cause that its error's own
/// message already quotes (an I/O error inside "path: cause") is not repeated.
fn error_text(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let part = cause.to_string();
        if text.contains(&part) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&part);
    }
    text
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

fn print(text: &str) -> Result<()> {
    let mut stdout = std::io::stdout().lock();
    stdout.write_all(text.as_bytes())?;
    stdout.flush()?;
    Ok(())
}

fn execute(command: Command) -> Result<()> {
    match command {
        Command::Run {
            scene,
            model,
            json,
            out,
        } => {
            let scene = scene.load()?;
            let run = study::run(&scene, model)?;
            if let Some(dir) = &out {
                write_run(dir, &scene, &run)?;
            }
            if json {
                print(&output::json::summary_json(&run.summary)?)
            } else {
                print(&output::text::summary_text(&run.summary)?)
            }
        }
        Command::Plan {
            scene,
            distance,
            aim,
            model,
            json,
        } => {
            if is_study(&scene.scene) {
                return plan_study(&scene.scene, &scene.set, aim, json);
            }
            let Some(distance) = distance else {
                anyhow::bail!("plan on a scene needs --distance METRES");
            };
            let scene = scene.load()?;
            let plan = study::plan(&scene, distance, model)?;
            if json {
                print(&output::json::plan_json(&plan)?)
            } else {
                print(&output::report::plan_text(&plan, distance, model)?)
            }
        }
        Command::Traverse {
            scene,
            goal,
            tolerance,
            max_hops,
            aim,
            travel_ratio,
            json,
            out,
        } => {
            let aim = study::Aim::from_name(&aim, travel_ratio)?;
            let scene = scene.load()?;
            let options = study::TraverseOptions {
                goal,
                tolerance,
                max_hops,
                aim,
            };
            let traverse = study::traverse(&scene, &options)?;
            if let Some(dir) = &out {
                output::write_folder(dir, &output::traverse_files(&scene, &traverse)?)
                    .with_context(|| format!("writing to {}", dir.display()))?;
            }
            if json {
                print(&output::json::traverse_json(&traverse)?)
            } else {
                print(&traverse_text(&traverse))
            }
        }
        Command::Sweep { sweep, out, jobs } => {
            let file = sweep.clone();
            let sweep = Sweep::load(&sweep)?;
            let options = study::SweepOptions {
                jobs,
                progress: true,
                ..Default::default()
            };
            let results = study::run_sweep(&sweep, &options)?;
            let failed = results.failures();
            if failed > 0 {
                eprintln!(
                    "{failed} of {} runs failed; their rows hold the error",
                    results.cases.len() * results.models.len()
                );
            }
            let dir = out.unwrap_or_else(|| default_out(&file));
            let written = output::write_sweep(&dir, &sweep, &results)?;
            let mut text = String::new();
            for path in written {
                text.push_str(&format!("wrote {}\n", path.display()));
            }
            print(&text)
        }
        Command::Compare { scene, json, out } => {
            let scene = scene.load()?;
            let comparison = study::compare(&scene)?;
            if let Some(dir) = &out {
                output::report::write_comparison(dir, &scene, &comparison)
                    .with_context(|| format!("writing to {}", dir.display()))?;
            }
            if json {
                print(&output::report::comparison_json(&comparison)?)
            } else {
                print(&output::report::comparison_table(&comparison)?)
            }
        }
        Command::Montecarlo {
            study,
            run,
            mode,
            out,
        } => montecarlo(study, run, mode, out),
        Command::Merge { out, shards } => study_text(&mc::merge(&out, &shards)?),
        Command::Check { scene } => {
            let path = scene.scene.clone();
            scene.load()?;
            print(&format!("{}: ok\n", path.display()))
        }
        Command::Drop {
            scene,
            speed,
            impact_angle,
            attitude,
            json,
        } => {
            let scene = scene.load()?;
            let d = study::simulate_drop(&scene, speed, impact_angle, attitude)?;
            if json {
                let mut v = serde_json::to_value(d)?;
                v["restitution"] = d.ratio().into();
                print(&format!("{}\n", serde_json::to_string_pretty(&v)?))
            } else {
                print(&format!(
                    "impact {} m/s at {}°, attitude {}°: rebound {} m/s at {}°, restitution {}\n",
                    speed,
                    impact_angle,
                    attitude,
                    short4(d.rebound_speed_mps),
                    short4(d.rebound_angle_deg),
                    short4(d.ratio())
                ))
            }
        }
        Command::Calibrate {
            scene,
            drops,
            fit,
            json,
        } => {
            let scene = scene.load()?;
            let mut reader =
                csv::Reader::from_path(&drops).with_context(|| format!("{}", drops.display()))?;
            let measured = reader
                .deserialize()
                .collect::<std::result::Result<Vec<study::Drop>, _>>()
                .with_context(|| format!("{}", drops.display()))?;
            let fit = fit
                .iter()
                .map(|f| {
                    let (path, value) = f
                        .split_once('=')
                        .with_context(|| format!("--fit {f}: expected PATH=VALUE"))?;
                    let start: f64 = value
                        .trim()
                        .parse()
                        .with_context(|| format!("--fit {f}: {value} is not a number"))?;
                    Ok(study::FitParameter::new(path.trim(), start))
                })
                .collect::<Result<Vec<_>>>()?;
            let c = study::calibrate(&scene, &measured, &fit)?;
            if json {
                print(&format!("{}\n", serde_json::to_string_pretty(&c)?))
            } else {
                print(&calibration_text(&c, &measured))
            }
        }
    }
}

/// Four significant digits.
fn short4(v: f64) -> String {
    format!("{}", format!("{v:.4e}").parse::<f64>().unwrap_or(v))
}

/// A calibration as its fields with their standard errors and the drops' residuals.
fn calibration_text(c: &study::Calibration, measured: &[study::Drop]) -> String {
    let mut text = format!("{:<40} {:>12} {:>12}\n", "field", "value", "std_error");
    for f in &c.parameters {
        let bound = if f.at_bound { " (at its bound)" } else { "" };
        text += &format!(
            "{:<40} {:>12} {:>12}{bound}\n",
            f.path,
            short4(f.value),
            short4(f.standard_error)
        );
    }
    text += &format!(
        "sigma {} m/s over {} drops, {} iterations{}\n",
        short4(c.sigma),
        measured.len(),
        c.iterations,
        if c.converged { "" } else { " (not converged)" }
    );
    text += &format!(
        "{:>10} {:>10} {:>10} {:>12} {:>12} {:>12} {:>12}\n",
        "speed", "angle", "attitude", "measured_e", "fitted_e", "res_vx", "res_vy"
    );
    for ((m, f), r) in measured.iter().zip(&c.fitted).zip(&c.residuals) {
        text += &format!(
            "{:>10} {:>10} {:>10} {:>12} {:>12} {:>12} {:>12}\n",
            m.speed_mps,
            m.impact_angle_deg,
            m.attitude_deg,
            short4(m.ratio()),
            short4(f.ratio()),
            short4(r.0),
            short4(r.1)
        );
    }
    text
}

/// A traverse as a table of its primitives and a verdict.
fn traverse_text(t: &study::Traverse) -> String {
    let mut text = format!(
        "{:<10} {:>10} {:>10} {:>12} {:>12} {:>10} {:>12}\n",
        "primitive", "start_s", "end_s", "x_start_m", "x_end_m", "rpm", "motor_J"
    );
    for p in &t.primitives {
        let kind = serde_json::to_value(p.kind).map_or(String::new(), |v| {
            v.as_str().unwrap_or_default().to_string()
        });
        text.push_str(&format!(
            "{kind:<10} {:>10.3} {:>10.3} {:>12.6} {:>12.6} {:>10.3} {:>12.6e}\n",
            p.start_s, p.end_s, p.x_start_m, p.x_end_m, p.flywheel_rpm, p.motor_energy_J
        ));
    }
    text.push_str(&format!(
        "reached: {} ({} hops, {} tumbles, {} self-rights) in {:.3} s, motor {:.6e} J, \
         final x {:.6} m, {:.6} m from the goal\n",
        t.reached,
        t.hops,
        t.tumbles,
        t.self_rights,
        t.time_s,
        t.motor_energy_J,
        t.final_x_m,
        t.final_distance_m
    ));
    if let Some(reason) = &t.reason {
        text.push_str(&format!("not reached: {reason}\n"));
    }
    text
}

fn default_out(file: &Path) -> PathBuf {
    let stem = file.file_stem().map(|s| s.to_string_lossy().into_owned());
    Path::new("out").join(stem.unwrap_or_else(|| "sweep".into()))
}

fn write_run(dir: &Path, scene: &Scene, run: &RunOutput) -> Result<()> {
    output::write_run(dir, scene, run).with_context(|| format!("writing to {}", dir.display()))?;
    Ok(())
}
