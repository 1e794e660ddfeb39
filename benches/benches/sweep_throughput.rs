//! The sweep's throughput (not a criterion benchmark: one measurement is a whole sweep). Runs
//! the same sweep of the three bogies over a grid of speeds once per worker count, each in a
//! fresh process (this binary again), so that each has its own peak memory; reports per worker
//! count the runs per second (wall time), the CPU time of the process (all its threads, from
//! `/proc/self/stat` in 10 ms ticks, so that other jobs sharing the machine can be told apart),
//! the peak resident memory (VmHWM), the speed-up over the first count and the memory per extra
//! worker.
//!
//! `cargo bench -p benches --bench sweep_throughput -- [RUNS] [--jobs 1,2] [--duration S]
//! [--output-step S]`
//!
//! RUNS (default 60) is rounded up to a multiple of 3: bw, bi and ba, each at RUNS / 3 speeds
//! evenly spaced over 6 to 8 m/s, into the study's 50 m curve, the study's 8 s with outputs
//! every 1 ms (or the options' values), as `tram sweep --model bw,bi,ba --grid speed=...
//! --jobs N` runs them (the summary only, no histories), into a temporary folder that is
//! removed afterwards. Linux only (`/proc`); a bad argument is a message and exit code 2.
use benches::ProcessUsage;
use std::path::PathBuf;
use std::process::{Command, ExitCode};
use tram::sweep::{BaseSettings, GridAxis, SweepDefinition, SweepOptions, SweepPlan, run_sweep};

/// What one sweep measured, in its own process.
#[derive(Debug, Clone, Copy)]
struct Measured {
    jobs: usize,
    runs: usize,
    failed: usize,
    wall_s: f64,
    /// CPU time of the sweep (the process's after it minus before it).
    cpu_s: f64,
    /// Peak resident memory before the sweep (the plan built) and at its end, KiB.
    base_kib: u64,
    peak_kib: u64,
}

struct Settings {
    runs: usize,
    jobs: Vec<usize>,
    /// `--duration` and `--output-step` (default: the study's 8 s and 1 ms).
    duration: Option<f64>,
    output_step: Option<f64>,
}

fn usage() -> String {
    "usage: sweep_throughput [RUNS] [--jobs 1,2] [--duration S] [--output-step S]".into()
}

fn parse_args(args: &[String]) -> Result<Settings, String> {
    let mut settings = Settings {
        runs: 60,
        jobs: vec![1, 2],
        duration: None,
        output_step: None,
    };
    let mut args = args.iter().filter(|a| *a != "--bench");
    while let Some(arg) = args.next() {
        let mut value = |flag: &str| args.next().ok_or_else(|| format!("{flag} needs a value"));
        match arg.as_str() {
            "--jobs" => settings.jobs = list_of_counts(value("--jobs")?)?,
            "--duration" => settings.duration = Some(seconds("--duration", value("--duration")?)?),
            "--output-step" => {
                settings.output_step = Some(seconds("--output-step", value("--output-step")?)?)
            }
            text => settings.runs = count(text)?,
        }
    }
    Ok(settings)
}

fn count(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(n) if n > 0 => Ok(n),
        _ => Err(format!(
            "`{text}` is not a positive whole number\n{}",
            usage()
        )),
    }
}

/// A number of seconds (the sweep's plan checks its range).
fn seconds(flag: &str, text: &str) -> Result<f64, String> {
    text.parse()
        .map_err(|_| format!("{flag} `{text}` is not a number\n{}", usage()))
}

fn list_of_counts(text: &str) -> Result<Vec<usize>, String> {
    text.split(',').map(|t| count(t.trim())).collect()
}

/// The sweep: the three bogies, each at `runs / 3` (rounded up) speeds over 6 to 8 m/s.
fn plan(settings: &Settings) -> Result<SweepPlan, String> {
    let runs = settings.runs;
    let speeds = runs.div_ceil(3);
    let values = (0..speeds)
        .map(|i| match speeds {
            1 => "7".to_string(),
            _ => format!("{}", 6.0 + 2.0 * i as f64 / (speeds - 1) as f64),
        })
        .collect();
    let axis = GridAxis {
        name: "speed".into(),
        values,
    };
    let base = BaseSettings {
        duration: settings.duration,
        output_step: settings.output_step,
        ..Default::default()
    };
    let models = ["bw", "bi", "ba"].map(String::from).to_vec();
    SweepPlan::new(SweepDefinition::grid(models, vec![axis], base)).map_err(|p| p.to_string())
}

/// In the worker process: runs the sweep with `jobs` threads and measures it.
fn measure(settings: &Settings, jobs: usize) -> Result<Measured, String> {
    let plan = plan(settings)?;
    let out = std::env::temp_dir().join(format!("tram-sweep-throughput-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let options = SweepOptions {
        out: out.clone(),
        jobs: Some(jobs),
        ..Default::default()
    };
    let before = ProcessUsage::now().ok_or("no /proc/self: Linux only")?;
    let outcome = run_sweep(&plan, &options, &());
    let after = ProcessUsage::now().ok_or("no /proc/self: Linux only")?;
    let _ = std::fs::remove_dir_all(&out);
    let outcome = outcome?;
    Ok(Measured {
        jobs,
        runs: outcome.ran,
        failed: outcome.failed,
        wall_s: outcome.wall_s,
        cpu_s: after.cpu_s - before.cpu_s,
        base_kib: before.peak_rss_kib,
        peak_kib: after.peak_rss_kib,
    })
}

impl Measured {
    fn to_line(self) -> String {
        format!(
            "measured {} {} {} {} {} {} {}",
            self.jobs,
            self.runs,
            self.failed,
            self.wall_s,
            self.cpu_s,
            self.base_kib,
            self.peak_kib
        )
    }

    fn from_line(line: &str) -> Option<Measured> {
        let w: Vec<&str> = line.strip_prefix("measured ")?.split(' ').collect();
        Some(Measured {
            jobs: w.first()?.parse().ok()?,
            runs: w.get(1)?.parse().ok()?,
            failed: w.get(2)?.parse().ok()?,
            wall_s: w.get(3)?.parse().ok()?,
            cpu_s: w.get(4)?.parse().ok()?,
            base_kib: w.get(5)?.parse().ok()?,
            peak_kib: w.get(6)?.parse().ok()?,
        })
    }

    fn rate(&self) -> f64 {
        self.runs as f64 / self.wall_s
    }
}

/// Runs this binary again as the worker of one measurement.
fn in_own_process(settings: &Settings, jobs: usize) -> Result<Measured, String> {
    let exe: PathBuf = std::env::current_exe().map_err(|e| format!("own path: {e}"))?;
    let mut command = Command::new(exe);
    command.args(["--worker", &jobs.to_string(), &settings.runs.to_string()]);
    for (flag, value) in [
        ("--duration", settings.duration),
        ("--output-step", settings.output_step),
    ] {
        if let Some(v) = value {
            command.args([flag, &v.to_string()]);
        }
    }
    let output = command.output().map_err(|e| format!("cannot start: {e}"))?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    stdout.lines().find_map(Measured::from_line).ok_or_else(|| {
        format!(
            "the worker with --jobs {jobs} printed no measurement ({}):\n{}",
            output.status,
            String::from_utf8_lossy(&output.stderr)
        )
    })
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

fn mib(kib: u64) -> f64 {
    kib as f64 / 1024.0
}

/// One row per worker count, the first the reference of the speed-up.
fn report_table(all: &[Measured]) {
    println!(
        "| jobs | runs | failed | wall (s) | runs/s | CPU (s) | CPU per run (s) | CPU / wall | peak RSS (MiB) | growth in the sweep (MiB) | speed-up | 1000 runs at this rate (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let first = all[0];
    for m in all {
        println!(
            "| {} | {} | {} | {:.2} | {:.2} | {:.2} | {:.3} | {:.2} | {:.1} | {:.1} | {:.2} | {:.0} |",
            m.jobs,
            m.runs,
            m.failed,
            m.wall_s,
            m.rate(),
            m.cpu_s,
            m.cpu_s / m.runs as f64,
            m.cpu_s / m.wall_s,
            mib(m.peak_kib),
            mib(m.peak_kib) - mib(m.base_kib),
            m.rate() / first.rate(),
            1000.0 / m.rate()
        );
    }
}

/// The memory of each worker count beyond the first's, per extra worker.
fn report_memory(all: &[Measured]) {
    let first = all[0];
    println!(
        "before the sweep (its plan built): peak RSS {:.1} MiB",
        mib(first.base_kib)
    );
    for m in &all[1..] {
        let extra = m.jobs.saturating_sub(first.jobs).max(1);
        println!(
            "memory per worker beyond {}: {:.1} MiB ({} jobs: {:.1} MiB more than {})",
            first.jobs,
            (mib(m.peak_kib) - mib(first.peak_kib)) / extra as f64,
            m.jobs,
            mib(m.peak_kib) - mib(first.peak_kib),
            first.jobs
        );
    }
}

fn run_all(settings: &Settings) -> Result<(), String> {
    let runs = settings.runs.div_ceil(3) * 3;
    println!(
        "sweep of {runs} runs (bw, bi, ba x {} speeds, {} s, outputs every {} s), jobs {:?}; load average {}",
        runs / 3,
        settings.duration.unwrap_or(8.0),
        settings.output_step.unwrap_or(0.001),
        settings.jobs,
        load_average()
    );
    let mut all = Vec::new();
    for &jobs in &settings.jobs {
        let m = in_own_process(settings, jobs)?;
        eprintln!(
            "jobs {jobs}: {} runs in {:.2} s; load average {}",
            m.runs,
            m.wall_s,
            load_average()
        );
        all.push(m);
    }
    report_table(&all);
    println!();
    report_memory(&all);
    println!("load average at the end: {}", load_average());
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("--worker") => worker(&args[1..]),
        _ => parse_args(&args).and_then(|s| run_all(&s)),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("sweep_throughput: {e}");
            ExitCode::from(2)
        }
    }
}

/// `--worker JOBS RUNS [--duration S] [--output-step S]`: one measurement, as one line.
fn worker(args: &[String]) -> Result<(), String> {
    let jobs = count(args.first().ok_or_else(usage)?)?;
    let settings = parse_args(&args[1..])?;
    println!("{}", measure(&settings, jobs)?.to_line());
    Ok(())
}
