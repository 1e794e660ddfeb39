//! Composition: parts included with parameter overrides and prefixes.

use model_spec::{Diagnostic, Model, load};
use std::path::{Path, PathBuf};

/// Writes files into a fresh directory and returns it.
fn dir(test: &str, files: &[(&str, &str)]) -> PathBuf {
    let d = std::env::temp_dir().join(format!("model-spec-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    for (name, text) in files {
        let p = d.join(name);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
    d
}

fn ok(d: &Path) -> Model {
    load(&d.join("top.toml")).unwrap_or_else(|e| panic!("{e}"))
}

fn err(d: &Path) -> Vec<Diagnostic> {
    load(&d.join("top.toml")).expect_err("expected errors").0
}

const FRAME: &str = "[[body]]\nname = \"frame\"\nparent = \"ground\"\nmass = 10\n";

const WHEEL: &str = "\
[parameters]
x = 0.0
wheel_mass = \"2 * unit_mass\"

[[body]]
name = \"wheel\"
parent = \"frame\"
mass = \"wheel_mass\"
joint = { position = [\"x\", 0, 0], motions = [{ rotate = \"y\", coordinate = \"spin\" }] }

[[sensor]]
name = \"centre\"
body = \"wheel\"

[[force]]
name = \"bearing\"
type = \"joint_spring_damper\"
coordinate = \"spin\"
stiffness = 0
damping = 0.1
";

#[test]
fn prefix_twice_with_overrides() {
    let top = format!(
        "[parameters]\nunit_mass = 1.5\nbase = 2\n\n{FRAME}\n[[include]]\nfile = \"parts/wheel.toml\"\nprefix = \"front_\"\nparameters = {{ x = \"base / 2\" }}\n\n[[include]]\nfile = \"parts/wheel.toml\"\nprefix = \"rear_\"\nparameters = {{ x = \"-base / 2\", wheel_mass = 7 }}\n"
    );
    let d = dir("prefix", &[("top.toml", &top), ("parts/wheel.toml", WHEEL)]);
    let m = ok(&d);
    let bodies: Vec<&str> = m.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(bodies, ["frame", "front_wheel", "rear_wheel"]);
    let coords: Vec<&str> = m.coordinates.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(coords, ["front_spin", "rear_spin"]);
    let sensors: Vec<&str> = m.sensors.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(sensors, ["front_centre", "rear_centre"]);
    assert_eq!(m.forces[1].name(), "rear_bearing");
    let v = m.parameter_values(None);
    assert_eq!(m.bodies[1].joint.offset.position[0].eval(&v), 1.0);
    assert_eq!(m.bodies[2].joint.offset.position[0].eval(&v), -1.0);
    // The part's default uses the includer's parameter; the override replaces it.
    assert_eq!(m.bodies[1].mass.eval(&v), 3.0);
    assert_eq!(m.bodies[2].mass.eval(&v), 7.0);
    assert_eq!(m.bodies[1].parent, Some(0));
    assert!(m.parameters.iter().any(|p| p.name == "front_wheel_mass"));
}

#[test]
fn override_can_make_a_parameter_runtime() {
    let top = format!(
        "[parameters]\nunit_mass = 1\n\n{FRAME}\n[[include]]\nfile = \"w.toml\"\nparameters = {{ x = {{ value = 0.5, runtime = true }} }}\n"
    );
    let d = dir("runtime", &[("top.toml", &top), ("w.toml", WHEEL)]);
    assert_eq!(ok(&d).runtime_parameters(), vec![("x".to_string(), 0.5)]);
}

#[test]
fn unknown_override_parameter() {
    let top = format!(
        "[parameters]\nunit_mass = 1\n\n{FRAME}\n[[include]]\nfile = \"w.toml\"\nparameters = {{ xx = 1 }}\n"
    );
    let d = dir("unknown-override", &[("top.toml", &top), ("w.toml", WHEEL)]);
    let e = err(&d);
    assert_eq!(e.len(), 1, "{e:#?}");
    assert!(e[0].file.ends_with("top.toml"));
    assert_eq!((e[0].line, e[0].column), (11, 16));
    assert!(
        e[0].message.contains("has no parameter `xx`"),
        "{}",
        e[0].message
    );
    assert_eq!(e[0].help.as_deref(), Some("did you mean `x`?"));
}

#[test]
fn error_inside_a_part_points_into_the_part() {
    let part = WHEEL.replace("parent = \"frame\"", "parent = \"fram\"");
    let top =
        format!("[parameters]\nunit_mass = 1\n\n{FRAME}\n[[include]]\nfile = \"parts/w.toml\"\n");
    let d = dir("part-error", &[("top.toml", &top), ("parts/w.toml", &part)]);
    let e = err(&d);
    assert_eq!(e.len(), 1, "{e:#?}");
    assert!(e[0].file.ends_with("parts/w.toml"), "{}", e[0].file);
    assert_eq!((e[0].line, e[0].column), (7, 10));
    assert_eq!(e[0].help.as_deref(), Some("did you mean `frame`?"));
}

#[test]
fn syntax_error_inside_a_part() {
    let top = format!("{FRAME}\n[[include]]\nfile = \"p.toml\"\n");
    let d = dir(
        "part-syntax",
        &[
            ("top.toml", &top),
            (
                "p.toml",
                "[[body]]\nname = \"x\"\nparent = \"frame\"\nmass = [1\n",
            ),
        ],
    );
    let e = err(&d);
    assert!(e[0].file.ends_with("p.toml"), "{}", e[0].file);
    assert_eq!(e[0].line, 4);
}

#[test]
fn include_cycle() {
    let top = format!("{FRAME}\n[[include]]\nfile = \"a.toml\"\n");
    let a = "[[include]]\nfile = \"b.toml\"\n";
    let b = "[[include]]\nfile = \"a.toml\"\n";
    let d = dir("cycle", &[("top.toml", &top), ("a.toml", a), ("b.toml", b)]);
    let e = err(&d);
    assert_eq!(e.len(), 1, "{e:#?}");
    assert!(e[0].file.ends_with("b.toml"));
    assert_eq!((e[0].line, e[0].column), (2, 8));
    assert_eq!(e[0].message, "include cycle: a.toml -> b.toml -> a.toml");
}

#[test]
fn a_model_including_itself() {
    let top = format!("{FRAME}\n[[include]]\nfile = \"top.toml\"\n");
    let d = dir("self", &[("top.toml", &top)]);
    assert_eq!(err(&d)[0].message, "include cycle: top.toml -> top.toml");
}

#[test]
fn missing_part() {
    let top = format!("{FRAME}\n[[include]]\nfile = \"nope.toml\"\n");
    let d = dir("missing", &[("top.toml", &top)]);
    let e = err(&d);
    assert_eq!((e[0].line, e[0].column), (7, 8));
    assert!(
        e[0].message.starts_with("cannot read the part"),
        "{}",
        e[0].message
    );
}

#[test]
fn a_part_has_no_model_section() {
    let top = format!("{FRAME}\n[[include]]\nfile = \"p.toml\"\n");
    let d = dir(
        "model-in-part",
        &[("top.toml", &top), ("p.toml", "[model]\nname = \"x\"\n")],
    );
    let e = err(&d);
    assert!(e[0].file.ends_with("p.toml"));
    assert_eq!((e[0].line, e[0].column), (1, 1));
    assert_eq!(e[0].message, "a part cannot have a [model] section");
}

#[test]
fn duplicate_names_across_instances() {
    let top = format!(
        "[parameters]\nunit_mass = 1\n\n{FRAME}\n[[include]]\nfile = \"w.toml\"\n\n[[include]]\nfile = \"w.toml\"\n"
    );
    let d = dir("dup", &[("top.toml", &top), ("w.toml", WHEEL)]);
    let e = err(&d);
    assert!(
        e.iter()
            .any(|d| d.message == "duplicate body name `wheel`" && d.line == 6),
        "{e:#?}"
    );
    assert!(
        e.iter()
            .any(|d| d.message == "duplicate parameter name `x`"),
        "{e:#?}"
    );
}

#[test]
fn a_part_included_several_times_reports_its_error_once_with_every_include() {
    let part = WHEEL.replace("parent = \"frame\"", "parent = \"fram\"");
    let top = format!(
        "[parameters]\nunit_mass = 1\n\n{FRAME}\n[[include]]\nfile = \"w.toml\"\nprefix = \"a_\"\n\n[[include]]\nfile = \"w.toml\"\nprefix = \"b_\"\n\n[[include]]\nfile = \"w.toml\"\nprefix = \"c_\"\n"
    );
    let d = dir(
        "part-error-thrice",
        &[("top.toml", &top), ("w.toml", &part)],
    );
    let e = err(&d);
    assert_eq!(e.len(), 1, "{e:#?}");
    assert_eq!((e[0].line, e[0].column), (7, 10));
    let t = d.join("top.toml").display().to_string();
    assert_eq!(
        e[0].included_at,
        [
            format!("{t}:10:8"),
            format!("{t}:14:8"),
            format!("{t}:18:8")
        ]
    );
    let text = e[0].to_string();
    assert!(
        text.ends_with(&format!(
            "  = note: in the part included at {t}:10:8, {t}:14:8, {t}:18:8\n"
        )),
        "{text}"
    );
}

#[test]
fn a_nested_part_names_the_outer_include_too() {
    let top =
        format!("[parameters]\nunit_mass = 1\n\n{FRAME}\n[[include]]\nfile = \"outer.toml\"\n");
    let outer = "[[include]]\nfile = \"inner.toml\"\n";
    let inner = "[[body]]\nname = \"x\"\nparent = \"nowhere\"\nmass = 1\n";
    let d = dir(
        "nested-site",
        &[
            ("top.toml", &top),
            ("outer.toml", outer),
            ("inner.toml", inner),
        ],
    );
    let e = err(&d);
    assert_eq!(e.len(), 1, "{e:#?}");
    let (o, t) = (
        d.join("outer.toml").display().to_string(),
        d.join("top.toml").display().to_string(),
    );
    assert_eq!(e[0].included_at, [format!("{o}:2:8 via {t}:10:8")]);
}

#[test]
fn a_missing_part_next_to_a_file_in_the_current_directory_says_so() {
    let top = format!("{FRAME}\n[[include]]\nfile = \"nope_not_here.toml\"\n");
    let e = model_spec::parse(&top, "top.toml", Path::new(""))
        .expect_err("missing part")
        .0;
    assert_eq!(
        e[0].help.as_deref(),
        Some("the path is relative to the including file's directory (here the current directory)")
    );
}

#[test]
fn a_file_that_cannot_be_read_has_no_position() {
    let e = load(Path::new("/nonexistent/model.toml")).expect_err("missing file");
    let text = e.to_string();
    assert!(
        text.starts_with("/nonexistent/model.toml: error: cannot read `/nonexistent/model.toml`: "),
        "{text}"
    );
    assert!(!text.contains(":0:0"), "{text}");
}
