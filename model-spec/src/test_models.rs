//! Model texts made by code, shared by the tests, the benchmarks and the measurements of
//! docs/performance.md ("Model size"), so that every figure there comes from the same model.
use crate::DynamicsForm;

/// A dense spatial chain of `bodies` bodies on three rotations each (z, y, x): every joint
/// offset by (0.1, 0.05, -0.5) from its parent, com (0.02, 0.01, -0.25), an inertia with a
/// product term, mass 1.5. Left out of the build (`build = false`); named by its file's stem.
pub fn dense_chain(bodies: usize, dynamics: DynamicsForm) -> String {
    let mut s = format!(
        "[model]\nbuild = false\ndynamics = \"{}\"\n\n",
        dynamics.name()
    );
    for i in 0..bodies {
        let parent = if i == 0 {
            "ground".to_string()
        } else {
            format!("b{}", i - 1)
        };
        let position = if i == 0 {
            "[0, 0, 0]"
        } else {
            "[0.1, 0.05, -0.5]"
        };
        s += &format!(
            "[[body]]\nname = \"b{i}\"\nparent = \"{parent}\"\nmass = 1.5\ncom = [0.02, 0.01, -0.25]\n\
             inertia = {{ ixx = 0.05, iyy = 0.06, izz = 0.02, ixy = 0.003 }}\n\
             joint = {{ position = {position}, motions = [{{ rotate = \"z\", coordinate = \"q{i}z\" }}, \
             {{ rotate = \"y\", coordinate = \"q{i}y\" }}, {{ rotate = \"x\", coordinate = \"q{i}x\" }}] }}\n\n"
        );
    }
    s
}
