//! The Rust emitter: straight-line `f64` code for each generated function, built as
//! `TokenStream`s with `quote!` and formatted with prettyplease. Only nodes an output reaches
//! are emitted; outputs known to be zero are never written (buffers are zero-filled first).
use crate::equations::Equations;
use crate::formalism::sensors::SENSOR_HEADER;
use crate::info::model_info;
use crate::symbolic::{Fn1, Fn2, Graph, Input, Node, Sym};
use model_spec::Model;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::fmt;

pub const GENERATOR_VERSION: &str = env!("CARGO_PKG_VERSION");

/// Operation counts of one generated function.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Stats {
    pub function: String,
    pub lines: usize,
    pub additions: usize,
    pub multiplications: usize,
    pub divisions: usize,
    pub negations: usize,
    pub trig: usize,
    pub sqrt: usize,
    pub other: usize,
}

impl fmt::Display for Stats {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(
            f,
            "{:<22} {:>6} lines {:>6} add {:>6} mul {:>4} div {:>5} neg {:>4} trig {:>4} sqrt {:>4} other",
            self.function,
            self.lines,
            self.additions,
            self.multiplications,
            self.divisions,
            self.negations,
            self.trig,
            self.sqrt,
            self.other
        )
    }
}

/// The generated module of one model.
pub struct GeneratedSource {
    pub module: String,
    pub type_name: String,
    pub code: String,
    pub stats: Vec<Stats>,
}

/// Generates the module for `model`. `source` names the spec file in the header.
pub fn generate(model: &Model, source: &str) -> GeneratedSource {
    let eq = Equations::build(model);
    let info = model_info(model);
    let nq = eq.nq;
    let ty = format_ident!("{}", type_name(&model.name));
    let sensor_len = SENSOR_HEADER + 6 * nq;

    let mass_targets = || {
        let pairs = (0..nq).flat_map(|i| (0..=i).map(move |j| (i, j)));
        pairs.map(move |(i, j)| {
            let (ij, ji) = (index(i * nq + j), index(j * nq + i));
            if i == j {
                vec![quote!(m[#ij])]
            } else {
                vec![quote!(m[#ij]), quote!(m[#ji])]
            }
        })
    };
    let vec_targets = |name: &str, n: usize| {
        let id = format_ident!("{}", name);
        (0..n)
            .map(move |i| {
                let i = index(i);
                vec![quote!(#id[#i])]
            })
            .collect::<Vec<_>>()
    };
    let sensor_targets: Vec<Vec<TokenStream>> = (0..eq.sensors.len())
        .flat_map(|s| (0..sensor_len).map(move |r| vec![sensor_target(s, r)]))
        .collect();

    let mut stats = Vec::new();
    let mut function =
        |name: &str, outputs: Vec<Sym>, targets: Vec<Vec<TokenStream>>, prelude: TokenStream| {
            let (body, st) = function_body(&eq.graph, name, &outputs, &targets);
            stats.push(st);
            quote! { #prelude #body }
        };
    let m_pre = quote! { let m = &mut m[..NQ * NQ]; m.fill(0.0); };
    let b_pre = quote! { let bias = &mut bias[..NQ]; bias.fill(0.0); };
    let f_pre = quote! { let q_forces = &mut q_forces[..NQ]; q_forces.fill(0.0); };
    let s_pre = quote! { for s in sensors.iter_mut() { s.jacobian.fill(0.0); s.acceleration_bias = [0.0; 6]; } };

    let mass_body = function(
        "mass_matrix",
        eq.mass_lower.clone(),
        mass_targets().collect(),
        m_pre.clone(),
    );
    let bias_body = function(
        "bias",
        eq.bias.clone(),
        vec_targets("bias", nq),
        b_pre.clone(),
    );
    let mut both_out = eq.mass_lower.clone();
    both_out.extend(&eq.bias);
    let mut both_targets: Vec<_> = mass_targets().collect();
    both_targets.extend(vec_targets("bias", nq));
    let both_body = function(
        "mass_matrix_and_bias",
        both_out,
        both_targets,
        quote! { #m_pre #b_pre },
    );
    let forces_body = function(
        "forces",
        eq.forces.clone(),
        vec_targets("q_forces", nq),
        f_pre,
    );
    let sensors_body = function("sensors", eq.sensor_outputs(), sensor_targets, s_pre);
    let m_constraints = eq.constraints.phi.len();
    let constraint_items = if m_constraints == 0 {
        quote! {}
    } else {
        let targets = constraint_targets(m_constraints, nq);
        let c_pre = quote! { out.phi.fill(0.0); out.phi_q.fill(0.0); out.phi_t.fill(0.0); out.gamma.fill(0.0); };
        let body = function("constraints", eq.constraint_outputs(), targets, c_pre);
        let m_lit = index(m_constraints);
        quote! {
            fn constraint_count(&self) -> usize { #m_lit }
            fn constraints(&self, x: &Inputs, out: &mut ConstraintEval) { #body }
        }
    };

    let name = &model.name;
    let (ncoord, nd, np, ns) = (
        index(nq),
        index(info.driven.len()),
        index(info.parameters.len()),
        index(info.sensors.len()),
    );
    let coords = &info.coordinates;
    let driven = &info.driven;
    let sensors = &info.sensors;
    let (pnames, pvalues): (Vec<&String>, Vec<Literal>) = info
        .parameters
        .iter()
        .map(|(n, v)| (n, float_literal(*v)))
        .unzip();
    let bodies = index(info.bodies);
    let doc = format!("Equations of motion of the `{name}` model, generated from `{source}`.");
    let items = quote! {
        #[allow(unused_imports)]
        use model_api::{ConstraintEval, Dynamics, GeneratedModel, Inputs, ModelInfo, SensorKinematics};

        const NQ: usize = #ncoord;

        #[doc = #doc]
        pub struct #ty { info: ModelInfo }

        impl Default for #ty {
            fn default() -> Self {
                #ty { info: ModelInfo {
                    name: #name.to_string(),
                    coordinates: vec![#(#coords.to_string()),*],
                    driven: vec![#(#driven.to_string()),*],
                    parameters: vec![#((#pnames.to_string(), #pvalues)),*],
                    sensors: vec![#(#sensors.to_string()),*],
                    bodies: #bodies,
                } }
            }
        }

        impl GeneratedModel for #ty {
            const NAME: &'static str = #name;
            const NQ: usize = NQ;
            const ND: usize = #nd;
            const NP: usize = #np;
            const NSENSORS: usize = #ns;
            const COORDINATES: &'static [&'static str] = &[#(#coords),*];
        }

        #[allow(unused_variables, clippy::all)]
        impl Dynamics for #ty {
            fn info(&self) -> &ModelInfo { &self.info }
            fn mass_matrix(&self, x: &Inputs, m: &mut [f64]) { #mass_body }
            fn bias(&self, x: &Inputs, bias: &mut [f64]) { #bias_body }
            fn mass_matrix_and_bias(&self, x: &Inputs, m: &mut [f64], bias: &mut [f64]) { #both_body }
            fn forces(&self, x: &Inputs, q_forces: &mut [f64]) { #forces_body }
            fn sensors(&self, x: &Inputs, sensors: &mut [SensorKinematics]) { #sensors_body }
            #constraint_items
        }
    };
    let file: syn::File = syn::parse2(items).expect("the emitter produced invalid Rust");
    let body = prettyplease::unparse(&file);
    let header = format!(
        "// Generated by codegen {GENERATOR_VERSION} from `{source}` (model `{name}`). Do not edit by hand:\n\
         // edit the spec and rebuild. Coordinates: {}.\n",
        coords.join(", ")
    );
    let code = header + &body;
    for s in &mut stats {
        s.lines = count_lines(&code, &s.function);
    }
    GeneratedSource {
        module: module_name(&model.name),
        type_name: ty.to_string(),
        code,
        stats,
    }
}

/// Lines of the function body named `name` in formatted code.
fn count_lines(code: &str, name: &str) -> usize {
    let start = format!("fn {name}(");
    let Some(at) = code.find(&start) else {
        return 0;
    };
    let mut depth = 0i32;
    let mut lines = 0;
    for line in code[at..].lines() {
        lines += 1;
        depth += line.matches('{').count() as i32 - line.matches('}').count() as i32;
        if depth <= 0 && lines > 1 {
            break;
        }
    }
    lines
}

/// `out.phi[i]`, then `out.phi_q[..]` (m x nq), `out.phi_t[i]`, `out.gamma[i]`.
fn constraint_targets(m: usize, nq: usize) -> Vec<Vec<TokenStream>> {
    let field = |name: &str, n: usize| {
        let f = format_ident!("{}", name);
        (0..n).map(move |i| {
            let i = index(i);
            vec![quote!(out.#f[#i])]
        })
    };
    field("phi", m)
        .chain(field("phi_q", m * nq))
        .chain(field("phi_t", m))
        .chain(field("gamma", m))
        .collect()
}

fn sensor_target(s: usize, r: usize) -> TokenStream {
    let (field, i) = match r {
        0..3 => ("position", r),
        3..12 => ("rotation", r - 3),
        12..15 => ("velocity", r - 12),
        15..18 => ("angular_velocity", r - 15),
        18..24 => ("acceleration_bias", r - 18),
        _ => ("jacobian", r - SENSOR_HEADER),
    };
    let (f, s, i) = (format_ident!("{}", field), index(s), index(i));
    quote!(sensors[#s].#f[#i])
}

/// The operands a node is emitted with: a - b for a + (-b) reads b directly.
fn emitted_operands(g: &Graph, node: Node) -> Vec<Sym> {
    match node {
        Node::Add(a, b) => match (g.node(a), g.node(b)) {
            (_, Node::Neg(c)) => vec![a, c],
            (Node::Neg(c), _) => vec![b, c],
            _ => vec![a, b],
        },
        other => crate::symbolic::operands(other).collect(),
    }
}

/// Statements computing `outputs` and storing each into its targets; zero outputs skipped.
fn function_body(
    g: &Graph,
    name: &str,
    outputs: &[Sym],
    targets: &[Vec<TokenStream>],
) -> (TokenStream, Stats) {
    let mut live = vec![false; g.len()];
    for o in outputs {
        live[o.0 as usize] = true;
    }
    for i in (0..g.len()).rev() {
        if live[i] {
            for op in emitted_operands(g, g.nodes()[i]) {
                live[op.0 as usize] = true;
            }
        }
    }
    let mut stats = Stats {
        function: name.to_string(),
        ..Stats::default()
    };
    let mut names: Vec<Option<TokenStream>> = vec![None; g.len()];
    let mut lets = Vec::new();
    let mut counter = 0usize;
    for (i, node) in g.nodes().iter().enumerate() {
        if !live[i] {
            continue;
        }
        let r = |s: Sym| {
            names[s.0 as usize]
                .clone()
                .expect("operand emitted before use")
        };
        let value = match *node {
            Node::Const(bits) => {
                names[i] = Some(constant_tokens(f64::from_bits(bits)));
                continue;
            }
            Node::Input(input) => {
                let (id, source) = (input_ident(input), input_source(input));
                lets.push(quote! { let #id = #source; });
                names[i] = Some(quote!(#id));
                continue;
            }
            Node::Add(a, b) => {
                stats.additions += 1;
                match (g.node(a), g.node(b)) {
                    (_, Node::Neg(c)) => {
                        let (a, c) = (r(a), r(c));
                        quote!(#a - #c)
                    }
                    (Node::Neg(c), _) => {
                        let (b, c) = (r(b), r(c));
                        quote!(#b - #c)
                    }
                    _ => {
                        let (a, b) = (r(a), r(b));
                        quote!(#a + #b)
                    }
                }
            }
            Node::Mul(a, b) => {
                stats.multiplications += 1;
                let (a, b) = (r(a), r(b));
                quote!(#a * #b)
            }
            Node::Div(a, b) => {
                stats.divisions += 1;
                let (a, b) = (r(a), r(b));
                quote!(#a / #b)
            }
            Node::Neg(a) => {
                stats.negations += 1;
                let a = r(a);
                quote!(-#a)
            }
            Node::F1(f, a) => {
                match f {
                    Fn1::Sqrt => stats.sqrt += 1,
                    Fn1::Sin | Fn1::Cos | Fn1::Tan | Fn1::Asin | Fn1::Acos | Fn1::Atan => {
                        stats.trig += 1
                    }
                    _ => stats.other += 1,
                }
                let m = format_ident!("{}", f.method());
                let a = r(a);
                quote!(#a.#m())
            }
            Node::F2(f, a, b) => {
                match f {
                    Fn2::Atan2 => stats.trig += 1,
                    _ => stats.other += 1,
                }
                let m = format_ident!("{}", f.method());
                let (a, b) = (r(a), r(b));
                quote!(#a.#m(#b))
            }
        };
        let id = intermediate_ident(g, *node, &mut counter);
        lets.push(quote! { let #id: f64 = #value; });
        names[i] = Some(quote!(#id));
    }
    let stores = outputs
        .iter()
        .zip(targets)
        .filter(|(o, _)| g.constant(**o) != Some(0.0))
        .flat_map(|(o, ts)| {
            // a constant stored as it is needs no parentheses around its sign
            let v = match g.constant(*o) {
                Some(c) if c.is_finite() && c < 0.0 => {
                    let l = float_literal(-c);
                    quote!(-#l)
                }
                _ => names[o.0 as usize].clone().expect("output emitted"),
            };
            ts.iter()
                .map(move |t| quote! { #t = #v; })
                .collect::<Vec<_>>()
        });
    let stores: Vec<TokenStream> = stores.collect();
    (quote! { #(#lets)* #(#stores)* }, stats)
}

/// sin and cos of a coordinate get readable names (`sin_q3`); other intermediates `t12`.
fn intermediate_ident(g: &Graph, node: Node, counter: &mut usize) -> Ident {
    if let Node::F1(f @ (Fn1::Sin | Fn1::Cos), a) = node
        && let Node::Input(input) = g.node(a)
    {
        return format_ident!("{}_{}", f.method(), input_ident(input));
    }
    *counter += 1;
    format_ident!("t{}", *counter - 1)
}

fn input_ident(input: Input) -> Ident {
    match input {
        Input::Q(i) => format_ident!("q{}", i),
        Input::Qd(i) => format_ident!("qd{}", i),
        Input::Driven(i) => format_ident!("drv{}", i),
        Input::DrivenRate(i) => format_ident!("drv_rate{}", i),
        Input::DrivenAcc(i) => format_ident!("drv_acc{}", i),
        Input::Param(i) => format_ident!("p{}", i),
        Input::Time => Ident::new("time", Span::call_site()),
    }
}

/// An index as an unsuffixed literal (`3`, not `3usize`), for readable code.
fn index(i: usize) -> Literal {
    Literal::usize_unsuffixed(i)
}

fn input_source(input: Input) -> TokenStream {
    match input {
        Input::Q(i) => {
            let i = index(i as usize);
            quote!(x.q[#i])
        }
        Input::Qd(i) => {
            let i = index(i as usize);
            quote!(x.qd[#i])
        }
        Input::Driven(i) => driven_source(i, 0),
        Input::DrivenRate(i) => driven_source(i, 1),
        Input::DrivenAcc(i) => driven_source(i, 2),
        Input::Param(i) => {
            let i = index(i as usize);
            quote!(x.params[#i])
        }
        Input::Time => quote!(x.t),
    }
}

fn driven_source(i: u16, k: usize) -> TokenStream {
    let (i, k) = (index(i as usize), index(k));
    quote!(x.driven[#i][#k])
}

fn float_literal(x: f64) -> Literal {
    Literal::f64_unsuffixed(x)
}

fn constant_tokens(x: f64) -> TokenStream {
    if x.is_nan() {
        quote!(f64::NAN)
    } else if x.is_infinite() {
        if x > 0.0 {
            quote!(f64::INFINITY)
        } else {
            quote!(f64::NEG_INFINITY)
        }
    } else if x < 0.0 {
        let l = float_literal(-x);
        quote!((-#l))
    } else {
        let l = float_literal(x);
        quote!(#l)
    }
}

/// `bogie_tree` -> `BogieTree`.
pub fn type_name(model: &str) -> String {
    let mut out = String::new();
    for part in module_name(model).split('_').filter(|p| !p.is_empty()) {
        let mut c = part.chars();
        if let Some(first) = c.next() {
            out.extend(first.to_uppercase());
            out.push_str(c.as_str());
        }
    }
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert_str(0, "Model");
    }
    out
}

/// A valid module identifier from a model name.
pub fn module_name(model: &str) -> String {
    let mut s: String = model
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    let reserved = [
        "gen", "try", "async", "await", "dyn", "abstract", "become", "box", "final", "macro",
        "override", "priv", "typeof", "unsized", "virtual", "yield",
    ];
    if s.is_empty()
        || s.starts_with(|c: char| c.is_ascii_digit())
        || reserved.contains(&s.as_str())
        || syn::parse_str::<Ident>(&s).is_err()
    {
        s.insert_str(0, "model_");
    }
    s
}
