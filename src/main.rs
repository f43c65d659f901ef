//! The hopsim command line: parse, call the library, print. No physics here.

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use hopsim::output;
use hopsim::scene::{Override, Scene, Sweep};
use hopsim::study;
use hopsim::{Model, RunOutput};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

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
    /// The flywheel speed for a hop of a given distance (Eq 30, or numerically).
    Plan {
        #[command(flatten)]
        scene: SceneArgs,
        /// m, hop distance back to launch height.
        #[arg(long)]
        distance: f64,
        /// Model: analytic (Eq 30), reduced or engine (root finding on the model).
        #[arg(long, default_value = "analytic")]
        model: Model,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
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
    /// Validate a scene and exit.
    Check {
        #[command(flatten)]
        scene: SceneArgs,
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
    match execute(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if is_broken_pipe(&e) {
                return ExitCode::SUCCESS;
            }
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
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
                print(&output::text::summary_text(&run.summary))
            }
        }
        Command::Plan {
            scene,
            distance,
            model,
            json,
        } => {
            let scene = scene.load()?;
            let plan = study::plan(&scene, distance, model)?;
            if json {
                print(&output::json::plan_json(&plan)?)
            } else {
                print(&output::report::plan_text(&plan, distance, model))
            }
        }
        Command::Sweep { sweep, out, jobs } => {
            let file = sweep.clone();
            let sweep = Sweep::load(&sweep)?;
            let options = study::SweepOptions {
                jobs,
                progress: true,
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
                print(&output::report::comparison_json(&comparison))
            } else {
                print(&output::report::comparison_table(&comparison))
            }
        }
        Command::Check { scene } => {
            let path = scene.scene.clone();
            scene.load()?;
            print(&format!("{}: ok\n", path.display()))
        }
    }
}

fn default_out(file: &Path) -> PathBuf {
    let stem = file.file_stem().map(|s| s.to_string_lossy().into_owned());
    Path::new("out").join(stem.unwrap_or_else(|| "sweep".into()))
}

fn write_run(dir: &Path, scene: &Scene, run: &RunOutput) -> Result<()> {
    output::write_run(dir, scene, run).with_context(|| format!("writing to {}", dir.display()))?;
    Ok(())
}
