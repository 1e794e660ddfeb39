//! `tram contact`: the wheel-rail contact calculator. A cylindrical tread of radius R_w on a rail
//! head of transverse radius R_r under a normal load: the Hertz ellipse, Kalker's coefficients
//! and the creep forces of the chosen law for one creepage (physics.md 3.2).
use super::CliError;
use sim::contact::{CreepModel, Creepage, Material, WheelRailModel, tread_forces, tread_patch};
use sim::contact::{STEEL_POISSON_RATIO, STEEL_YOUNG_MODULUS, TREAD_FRICTION};

/// The tangential law, as named on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelArg {
    /// Kalker's linear theory.
    Linear,
    /// White et al. / Garg and Dukkipati saturation with the angle rule.
    Saturated,
    /// Shen-Hedrick-Elkins scaling.
    She,
    /// Kalker's simplified theory (FASTSIM, 44 x 44, parabolic bound).
    Fastsim,
}

impl From<ModelArg> for CreepModel {
    fn from(m: ModelArg) -> Self {
        match m {
            ModelArg::Linear => CreepModel::Linear,
            ModelArg::Saturated => CreepModel::Saturated,
            ModelArg::She => CreepModel::ShenHedrickElkins,
            ModelArg::Fastsim => CreepModel::Fastsim,
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct ContactArgs {
    /// Normal load N (newtons).
    #[arg(long, allow_negative_numbers = true)]
    pub load: f64,
    /// Rolling radius of the wheel's cylindrical tread (metres).
    #[arg(long, allow_negative_numbers = true)]
    pub wheel_radius: f64,
    /// Transverse radius of the rail head (metres).
    #[arg(long, allow_negative_numbers = true)]
    pub rail_radius: f64,
    /// Creepages XI_X,XI_Y,XI_SP (longitudinal, lateral, spin in 1/m) of the wheel relative to
    /// the rail.
    #[arg(long, allow_hyphen_values = true, value_name = "XI_X,XI_Y,XI_SP")]
    pub creepage: String,
    /// Tread friction coefficient f.
    #[arg(long, default_value_t = TREAD_FRICTION, allow_negative_numbers = true)]
    pub friction: f64,
    /// Tangential force law.
    #[arg(long, value_enum, default_value_t = ModelArg::Saturated)]
    pub model: ModelArg,
    /// Poisson's ratio of the steel.
    #[arg(long, default_value_t = STEEL_POISSON_RATIO, allow_negative_numbers = true)]
    pub poisson: f64,
    /// Young's modulus of the steel (pascals).
    #[arg(long, default_value_t = STEEL_YOUNG_MODULUS, allow_negative_numbers = true)]
    pub young_modulus: f64,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// The calculator's result, the fields of the JSON output.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ContactReport {
    pub a: f64,
    pub b: f64,
    pub a_over_b: f64,
    pub c11: f64,
    pub c22: f64,
    pub c23: f64,
    pub c33: f64,
    pub fx: f64,
    pub fy: f64,
    pub mz: f64,
    pub u: f64,
}

fn parse_creepage(text: &str) -> Result<Creepage, CliError> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(CliError::input(format!(
            "--creepage needs three comma-separated numbers XI_X,XI_Y,XI_SP, got '{text}'"
        )));
    }
    let mut values = [0.0; 3];
    for (value, (part, name)) in values
        .iter_mut()
        .zip(parts.iter().zip(["XI_X", "XI_Y", "XI_SP"]))
    {
        *value = part
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                CliError::input(format!(
                    "--creepage: {name} = '{part}' is not a finite number"
                ))
            })?;
    }
    Ok(Creepage::new(values[0], values[1], values[2]))
}

/// Upper bounds of the accepted inputs: far beyond any wheel-rail contact, and low enough that
/// the contact formulas stay finite (c^4 and the linear forces overflow past them).
const MAX_LOAD_N: f64 = 1e8;
const MAX_RADIUS_M: f64 = 1e3;
const FRICTION_RANGE: (f64, f64) = (1e-6, 10.0);
const MAX_CREEPAGE: f64 = 10.0;
const MAX_SPIN_PER_M: f64 = 1e4;

fn positive(name: &str, value: f64, max: f64, unit: &str) -> Result<f64, CliError> {
    if value.is_finite() && value > 0.0 && value <= max {
        Ok(value)
    } else {
        Err(CliError::input(format!(
            "{name} must be a positive number of {unit} up to {max:e}, got {value:?}"
        )))
    }
}

/// Compute the report (the work of `tram contact`, without printing).
pub fn compute(args: &ContactArgs) -> Result<ContactReport, CliError> {
    let load = positive("--load", args.load, MAX_LOAD_N, "newtons")?;
    let wheel_radius = positive("--wheel-radius", args.wheel_radius, MAX_RADIUS_M, "metres")?;
    let rail_radius = positive("--rail-radius", args.rail_radius, MAX_RADIUS_M, "metres")?;
    let friction = positive(
        "--friction",
        args.friction,
        FRICTION_RANGE.1,
        "(dimensionless)",
    )?;
    if friction < FRICTION_RANGE.0 {
        return Err(CliError::input(format!(
            "--friction must be at least {:e}, got {friction:?}",
            FRICTION_RANGE.0
        )));
    }
    let creepage = parse_creepage(&args.creepage)?;
    let (x, y, sp) = (creepage.longitudinal, creepage.lateral, creepage.spin);
    if x.abs() > MAX_CREEPAGE || y.abs() > MAX_CREEPAGE || sp.abs() > MAX_SPIN_PER_M {
        return Err(CliError::input(format!(
            "--creepage {x:?},{y:?},{sp:?}: |xi_x|, |xi_y| must be at most {MAX_CREEPAGE} and |xi_sp| at most {MAX_SPIN_PER_M:e} 1/m"
        )));
    }
    let material = Material::new(args.young_modulus, args.poisson)
        .map_err(|e| CliError::input(e.to_string()))?;
    let model = WheelRailModel {
        material,
        tread_friction: friction,
        creep_model: args.model.into(),
        ..Default::default()
    };
    // Both kinds of contact error (bad number, a/b outside Kalker's table) are bad input.
    let patch = tread_patch(&model, wheel_radius, rail_radius, load)
        .map_err(|e| CliError::input(e.to_string()))?;
    let (forces, u) = tread_forces(&model, &patch, creepage);
    let k = patch.coefficients;
    Ok(ContactReport {
        a: patch.ellipse.a,
        b: patch.ellipse.b,
        a_over_b: patch.ellipse.a_over_b(),
        c11: k.c11,
        c22: k.c22,
        c23: k.c23,
        c33: k.c33,
        fx: forces.fx,
        fy: forces.fy,
        mz: forces.mz,
        u,
    })
}

pub fn run(args: &ContactArgs) -> Result<(), CliError> {
    let report = compute(args)?;
    if args.json {
        let text = serde_json::to_string(&report).map_err(|e| CliError::failure(e.to_string()))?;
        println!("{text}");
        return Ok(());
    }
    let model = match args.model {
        ModelArg::Linear => "linear (Kalker)",
        ModelArg::Saturated => "saturated (White et al. / Garg and Dukkipati)",
        ModelArg::She => "Shen-Hedrick-Elkins",
        ModelArg::Fastsim => "FASTSIM (44 x 44, parabolic bound)",
    };
    println!(
        "wheel-rail contact: N = {} N, R_w = {} m, R_r = {} m, f = {}",
        args.load, args.wheel_radius, args.rail_radius, args.friction
    );
    println!("  creepage           xi_x, xi_y, xi_sp  {}", args.creepage);
    println!("  model              {model}");
    println!("Hertz ellipse");
    println!("  a (rolling)        {:>12.4} mm", report.a * 1e3);
    println!("  b (lateral)        {:>12.4} mm", report.b * 1e3);
    println!("  a/b                {:>12.4}", report.a_over_b);
    println!("Kalker coefficients (nu = {})", args.poisson);
    println!(
        "  C11 C22 C23 C33    {:.4} {:.4} {:.4} {:.4}",
        report.c11, report.c22, report.c23, report.c33
    );
    println!("Forces of the rail on the wheel");
    println!("  Fx                 {:>12.2} N", report.fx);
    println!("  Fy                 {:>12.2} N", report.fy);
    println!("  Mz                 {:>12.4} N m", report.mz);
    println!("  u = F'/(f N)       {:>12.4}", report.u);
    Ok(())
}
