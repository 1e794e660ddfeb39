//! `tram run`: the study's scenario for one or all bogies. Parses, runs each bogie into
//! `DIR/<model>/` (wheels.csv, bodies.csv, summary.json) with a progress bar per bogie, draws
//! the plots from the written folders, and ends with one comparison table of the bogies (or
//! the summaries as JSON). The work is in `sim::scenario`, `sim::run`, `tram::output`,
//! `tram::plots`.
use super::CliError;
use super::ScenarioFlags;
use super::report::comparison_table;
use crate::output::{FolderLock, ResultFiles, summary_json};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};
use sim::run::RunStatus;
use sim::scenario::Scenario;
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Bogies to run: bw, bi, ba, or all (comma-separated or repeated).
    #[arg(long, value_delimiter = ',', default_value = "all")]
    pub model: Vec<String>,
    /// Result folder: one subfolder per bogie, the comparison plots in DIR/plots.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    #[command(flatten)]
    pub scenario: ScenarioFlags,
    /// No progress bars and no table (errors and events still go to stderr).
    #[arg(long)]
    pub quiet: bool,
    /// Print the summaries (a JSON array, one per bogie) instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &RunArgs) -> Result<(), CliError> {
    let request = args.scenario.request(args.model.clone());
    let scenario = Scenario::resolve(&request).map_err(|p| CliError::input(p.to_string()))?;
    let models: Vec<&str> = scenario.models.iter().map(|l| l.model).collect();
    let _lock = FolderLock::take(&args.out, &format!("tram run --model {}", models.join(",")))
        .map_err(CliError::input)?;
    let mut failures = Vec::new();
    let mut summaries = Vec::new();
    for layout in &scenario.models {
        let vehicle = scenario
            .vehicle(layout)
            .map_err(|e| CliError::input(format!("{}: {e}", layout.model)))?;
        let dir = args.out.join(layout.model);
        let mut files = ResultFiles::create(&dir, &scenario, &vehicle)
            .map_err(|e| CliError::failure(format!("cannot write {}: {e}", dir.display())))?;
        let bar = progress_bar(layout.model, scenario.duration, args.quiet);
        let report = sim::run::run(&scenario, &vehicle, &mut files, &mut |t| {
            bar.set_position((t * 1e3).round() as u64)
        });
        bar.finish();
        let summary = summary_json(&scenario, &vehicle, &report, &files.summary);
        files
            .finish(&summary)
            .map_err(|e| CliError::failure(format!("cannot write {}: {e}", dir.display())))?;
        summaries.push(summary);
        match &report.status {
            RunStatus::Completed => {}
            RunStatus::WheelLift {
                t,
                wheel,
                normal_force,
            } => eprintln!(
                "{}: wheel {wheel} lifts off its rail at t = {t:.3} s (tread normal force {normal_force:.0} N); the run stops there",
                layout.model
            ),
            RunStatus::Failed { t, cause } => {
                eprintln!(
                    "error: {} failed at t = {t:.4} s: {cause}; results up to then are in {}",
                    layout.model,
                    dir.display()
                );
                failures.push(layout.model);
            }
        }
    }
    let models: Vec<String> = scenario
        .models
        .iter()
        .map(|l| l.model.to_string())
        .collect();
    // Plots of whatever was written, failed runs included; a plot that cannot be drawn is a
    // failure of the command, reported after the runs' own.
    let plotted = crate::plots::draw(&args.out, &models);
    if args.json {
        let text = serde_json::to_string_pretty(&serde_json::Value::Array(summaries))
            .map_err(|e| CliError::failure(format!("cannot print the summaries: {e}")))?;
        println!("{text}");
    } else if !args.quiet {
        print!("{}", comparison_table(&summaries));
        match &plotted {
            Ok(files) if !files.is_empty() => println!(
                "results: {} (plots in {})",
                args.out.display(),
                args.out.join("plots").display()
            ),
            _ => println!("results: {}", args.out.display()),
        }
    }
    if !failures.is_empty() {
        return Err(CliError::failure(format!(
            "{} of {} runs failed: {}",
            failures.len(),
            scenario.models.len(),
            failures.join(", ")
        )));
    }
    plotted
        .map(|_| ())
        .map_err(|e| CliError::failure(format!("plots: {e}")))
}

/// Simulated time done and the real-time factor so far, on stderr; hidden when stderr is not
/// a terminal or with --quiet. Positions are simulated milliseconds.
fn progress_bar(model: &str, duration: f64, quiet: bool) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(
        Some((duration * 1e3).round() as u64),
        ProgressDrawTarget::hidden(),
    );
    if quiet || !std::io::stderr().is_terminal() {
        return bar;
    }
    bar.set_draw_target(ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(
        "{prefix:>3} [{bar:40}] {simulated} of {total} simulated, {elapsed} wall, {rtf}",
    )
    .map(|s| {
        s.progress_chars("=> ")
            .with_key(
                "simulated",
                |p: &ProgressState, w: &mut dyn std::fmt::Write| {
                    let _ = write!(w, "{:.2} s", p.pos() as f64 * 1e-3);
                },
            )
            .with_key("total", |p: &ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{:.2} s", p.len().unwrap_or(0) as f64 * 1e-3);
            })
            .with_key("rtf", |p: &ProgressState, w: &mut dyn std::fmt::Write| {
                let wall = p.elapsed().as_secs_f64();
                let _ = if wall > 0.0 {
                    write!(w, "{:.2}x real time", p.pos() as f64 * 1e-3 / wall)
                } else {
                    write!(w, "-")
                };
            })
    })
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar.set_prefix(model.to_string());
    bar
}
