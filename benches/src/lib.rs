//! Shared setup for the benchmarks: the compiled-in models and their engines at a
//! reproducible, generic state (all coordinates and rates non-zero, so no term vanishes); a
//! sink that keeps nothing; and the process's CPU time and peak memory, read from `/proc`.
use codegen::{InterpretedModel, NumericModel};
use model_api::{ConstraintEval, Dynamics, Inputs, ModelInfo, SensorKinematics};
use std::sync::Mutex;
use std::time::Instant;

/// An engine of a model that threads can share (what a `Vehicle` takes).
pub type SharedModel = Box<dyn Dynamics + Send + Sync>;

fn spec(name: &str) -> model_spec::Model {
    model_spec::load(generated::spec_path(name).expect("compiled-in").as_ref()).expect("spec loads")
}

/// The three engines of one compiled-in model.
pub fn engines(name: &str) -> Vec<(&'static str, Box<dyn Dynamics>)> {
    let spec = spec(name);
    vec![
        (
            "generated",
            generated::by_name(name).expect("compiled-in") as Box<dyn Dynamics>,
        ),
        ("numeric", Box::new(NumericModel::new(spec.clone()))),
        ("interpreted", Box::new(InterpretedModel::new(&spec))),
    ]
}

/// The three engines of one compiled-in model, each `Send + Sync` so that a `Vehicle` can
/// hold it: the interpreter (whose scratch buffers sit in a `RefCell`) behind a lock, which
/// costs one uncontended lock per call (tens of nanoseconds against the interpreter's
/// microseconds per function of a bogie; `engines` has no lock, for the bare functions).
pub fn shared_engines(name: &str) -> Vec<(&'static str, SharedModel)> {
    let spec = spec(name);
    vec![
        ("generated", generated::by_name(name).expect("compiled-in")),
        ("numeric", Box::new(NumericModel::new(spec.clone()))),
        (
            "interpreted",
            Box::new(Locked::new(InterpretedModel::new(&spec))),
        ),
    ]
}

/// A model behind a mutex: `Sync` whatever its interior mutability.
pub struct Locked<M> {
    info: ModelInfo,
    model: Mutex<M>,
}

impl<M: Dynamics> Locked<M> {
    pub fn new(model: M) -> Locked<M> {
        Locked {
            info: model.info().clone(),
            model: Mutex::new(model),
        }
    }
    fn with<R>(&self, f: impl FnOnce(&M) -> R) -> R {
        f(&self.model.lock().unwrap_or_else(|p| p.into_inner()))
    }
}

impl<M: Dynamics> Dynamics for Locked<M> {
    fn info(&self) -> &ModelInfo {
        &self.info
    }
    fn mass_matrix(&self, x: &Inputs, m: &mut [f64]) {
        self.with(|model| model.mass_matrix(x, m))
    }
    fn bias(&self, x: &Inputs, bias: &mut [f64]) {
        self.with(|model| model.bias(x, bias))
    }
    fn mass_matrix_and_bias(&self, x: &Inputs, m: &mut [f64], bias: &mut [f64]) {
        self.with(|model| model.mass_matrix_and_bias(x, m, bias))
    }
    fn forces(&self, x: &Inputs, q_forces: &mut [f64]) {
        self.with(|model| model.forces(x, q_forces))
    }
    fn sensors(&self, x: &Inputs, sensors: &mut [SensorKinematics]) {
        self.with(|model| model.sensors(x, sensors))
    }
    fn sensors_to_velocity(&self, x: &Inputs, sensors: &mut [SensorKinematics]) {
        self.with(|model| model.sensors_to_velocity(x, sensors))
    }
    fn constraint_count(&self) -> usize {
        self.with(|model| model.constraint_count())
    }
    fn constraints(&self, x: &Inputs, out: &mut ConstraintEval) {
        self.with(|model| model.constraints(x, out))
    }
    fn constraints_to_velocity(&self, x: &Inputs, out: &mut ConstraintEval) {
        self.with(|model| model.constraints_to_velocity(x, out))
    }
}

/// A state with every entry non-zero: q_i = 0.1 + 0.05 i, q'_i = 0.3 - 0.07 i.
pub struct BenchState {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub driven: Vec<[f64; 3]>,
    pub params: Vec<f64>,
}

impl BenchState {
    pub fn new(model: &dyn Dynamics) -> BenchState {
        let info = model.info();
        let n = info.nq();
        BenchState {
            q: (0..n).map(|i| 0.1 + 0.05 * i as f64).collect(),
            qd: (0..n).map(|i| 0.3 - 0.07 * i as f64).collect(),
            driven: info.driven.iter().map(|_| [0.2, 0.1, 0.05]).collect(),
            params: info.default_parameters(),
        }
    }
    pub fn inputs(&self) -> model_api::Inputs<'_> {
        model_api::Inputs {
            q: &self.q,
            qd: &self.qd,
            driven: &self.driven,
            t: 0.0,
            params: &self.params,
        }
    }
}

/// A sink that keeps no sample: the run's cost without its output.
pub struct Discard;

impl sim::run::Sink for Discard {
    fn record(&mut self, _sample: &sim::vehicle::Sample) -> Result<(), String> {
        Ok(())
    }
}

/// What `/proc/self` says of this process (Linux; `None` elsewhere).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProcessUsage {
    /// User and system CPU time of all its threads so far, those that have ended included, s.
    pub cpu_s: f64,
    /// Peak resident memory (VmHWM), KiB.
    pub peak_rss_kib: u64,
}

impl ProcessUsage {
    pub fn now() -> Option<ProcessUsage> {
        let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
        let status = std::fs::read_to_string("/proc/self/status").ok()?;
        Some(ProcessUsage {
            cpu_s: cpu_seconds(&stat)?,
            peak_rss_kib: status_kib(&status, "VmHWM")?,
        })
    }
}

/// The kernel's unit of the times in `/proc/<pid>/stat`: USER_HZ, 100 on every Linux
/// architecture (proc(5); it is part of the ABI, whatever the kernel's own tick).
const USER_HZ: f64 = 100.0;

/// utime + stime (fields 14 and 15) of a `/proc/<pid>/stat` line, in seconds. The fields are
/// counted after the command name, which is in parentheses and may hold spaces.
pub fn cpu_seconds(stat: &str) -> Option<f64> {
    let after_name = &stat[stat.rfind(')')? + 1..];
    let fields: Vec<&str> = after_name.split_whitespace().collect();
    // after the name: field 3 (state) is at index 0, so field k is at index k - 3
    let utime: u64 = fields.get(11)?.parse().ok()?;
    let stime: u64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) as f64 / USER_HZ)
}

/// The value of `key` (e.g. `VmHWM`) in a `/proc/<pid>/status` text, in KiB.
pub fn status_kib(status: &str, key: &str) -> Option<u64> {
    let line = status.lines().find(|l| l.split(':').next() == Some(key))?;
    let mut words = line.split(':').nth(1)?.split_whitespace();
    let value = words.next()?.parse().ok()?;
    (words.next() == Some("kB")).then_some(value)
}

/// CPU time of this thread so far (s), from `/proc/thread-self/schedstat` (its first field is
/// the time on the CPU in ns); `None` where there is no such file.
pub fn thread_cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// Seconds `work` takes: this thread's CPU time, or the wall time without schedstat.
pub fn timed(work: impl FnOnce()) -> f64 {
    let (cpu, wall) = (thread_cpu_seconds(), Instant::now());
    work();
    match (cpu, thread_cpu_seconds()) {
        (Some(a), Some(b)) => b - a,
        _ => wall.elapsed().as_secs_f64(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_time_is_fields_14_and_15_after_a_name_with_spaces() {
        let stat = "4242 (tram (x) y) S 1 4242 4242 0 -1 4194304 2104 0 0 0 1234 56 0 0 20 0 \
                    3 0 98765 123456789 4321 18446744073709551615";
        let seconds = cpu_seconds(stat).unwrap();
        assert!((seconds - 12.90).abs() < 1e-12, "{seconds}");
        assert_eq!(cpu_seconds("4242 (tram) S 1 2"), None);
        assert_eq!(cpu_seconds("no parenthesis"), None);
    }

    #[test]
    fn status_values_are_read_in_kib() {
        let status = "Name:\ttram\nVmPeak:\t  812345 kB\nVmHWM:\t   53120 kB\nVmRSS:\t 40000 kB\n";
        assert_eq!(status_kib(status, "VmHWM"), Some(53_120));
        assert_eq!(status_kib(status, "VmRSS"), Some(40_000));
        assert_eq!(status_kib(status, "VmSwap"), None);
        assert_eq!(status_kib("VmHWM:\t 12 MB\n", "VmHWM"), None);
        assert_eq!(status_kib("VmHWM:\t many kB\n", "VmHWM"), None);
    }

    #[test]
    fn the_peak_memory_grows_by_what_is_touched() {
        let resident = |key| {
            let status = std::fs::read_to_string("/proc/self/status").expect("Linux's /proc");
            status_kib(&status, key).expect("the key is there")
        };
        let before = resident("VmRSS");
        let touched = std::hint::black_box(vec![1u8; 64 << 20]);
        let usage = ProcessUsage::now().expect("Linux's /proc");
        // 64 MiB written: the peak is at least the resident set before plus 60 MiB
        assert!(
            usage.peak_rss_kib >= before + (60 << 10),
            "before {before} KiB, peak {} KiB",
            usage.peak_rss_kib
        );
        assert_eq!(touched[touched.len() - 1], 1);
    }

    #[test]
    fn the_locked_interpreter_gives_the_interpreters_numbers() {
        let spec = spec("double_pendulum");
        let bare = InterpretedModel::new(&spec);
        let locked = Locked::new(InterpretedModel::new(&spec));
        let state = BenchState::new(&bare);
        let n = bare.info().nq();
        let (mut a, mut b) = (vec![0.0; n * n], vec![0.0; n * n]);
        bare.mass_matrix(&state.inputs(), &mut a);
        locked.mass_matrix(&state.inputs(), &mut b);
        assert_eq!(a, b);
        assert!(a[0] > 0.0, "M[0][0] = {}", a[0]);
        assert_eq!(locked.info(), bare.info());
    }
}
