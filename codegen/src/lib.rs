//! Symbolic engine, formalism and emitter.
