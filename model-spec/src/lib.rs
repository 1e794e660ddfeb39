//! The spec language of multibody models: TOML text -> validated [`Model`].
//!
//! The path is `raw` (serde schema with spans) -> `include` (parts expanded, names
//! scoped) -> `validate` (names, order, physics checks) -> [`Model`]. Every problem is a
//! [`Diagnostic`] with file:line:column; nothing in here panics on any input.
//! The format is described in `FORMAT.md`.

pub mod diagnostic;
pub mod expr;
pub mod include;
pub mod literal;
pub mod model;
pub mod raw;
pub mod test_models;
pub mod validate;

pub use diagnostic::{Diagnostic, Diagnostics};
pub use model::*;

use diagnostic::{Sink, Sources};
use std::path::{Path, PathBuf};

/// Reads a model file; includes are resolved relative to its directory.
pub fn load(path: &Path) -> Result<Model, Diagnostics> {
    let name = path.display().to_string();
    let (text, bad_utf8) = match include::read_source(path) {
        Ok(t) => t,
        Err(e) => {
            let sink = Sink {
                unreadable: vec![(name.clone(), format!("cannot read `{name}`: {e}"))],
                ..Sink::default()
            };
            return Err(sink.finish(&Sources::default()));
        }
    };
    let base = path.parent().unwrap_or(Path::new("."));
    let mut sources = Sources::default();
    let top = sources.add(&name, &text);
    if let Some(at) = bad_utf8 {
        let mut sink = Sink::default();
        sink.error(top, at..at + 1, "the file is not valid UTF-8 text");
        return Err(sink.finish(&sources));
    }
    run(
        sources,
        top,
        &stem(path),
        base,
        std::fs::canonicalize(path).ok(),
    )
}

/// Parses model text; `file_name` names it in diagnostics (its stem is the default model
/// name) and includes are resolved relative to `base_dir`.
pub fn parse(text: &str, file_name: &str, base_dir: &Path) -> Result<Model, Diagnostics> {
    let mut sources = Sources::default();
    let top = sources.add(file_name, text);
    let own = Path::new(file_name)
        .file_name()
        .and_then(|n| std::fs::canonicalize(base_dir.join(n)).ok());
    run(sources, top, &stem(Path::new(file_name)), base_dir, own)
}

fn run(
    mut sources: Sources,
    top: usize,
    name: &str,
    base: &Path,
    own: Option<PathBuf>,
) -> Result<Model, Diagnostics> {
    let mut sink = Sink::default();
    let flat = include::load_all(&mut sink, &mut sources, top, base, own);
    if !sink.is_empty() {
        // Without the whole schema, the checks below would mostly repeat the cause.
        return Err(sink.finish(&sources));
    }
    match validate::validate(flat, &sources, &mut sink, name) {
        Some(model) => Ok(model),
        None => Err(sink.finish(&sources)),
    }
}

/// The default model name: the file stem, made an identifier.
fn stem(path: &Path) -> String {
    let s = path
        .file_stem()
        .map_or_else(|| "model".into(), |s| s.to_string_lossy().into_owned());
    let s: String = s
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if s.starts_with(|c: char| c.is_ascii_digit()) || s.is_empty() {
        format!("m{s}")
    } else {
        s
    }
}
