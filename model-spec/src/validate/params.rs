//! Parameters: unique names, expressions over each other in any order (no cycles),
//! sorted so that each refers only to earlier ones, evaluated at their defaults.

use super::Ctx;

use crate::expr::{self, Ast};
use crate::include::FlatParam;
use crate::model::{Expr, Parameter};
use std::collections::HashMap;

impl Ctx<'_> {
    pub fn parameters(&mut self, params: &[FlatParam]) -> Vec<Parameter> {
        let mut seen = HashMap::new();
        let mut index: HashMap<&str, usize> = HashMap::new();
        for (i, p) in params.iter().enumerate() {
            if expr::is_reserved(&p.name) {
                let help =
                    "`pi` and the function names (sin, cos, ...) are reserved in expressions";
                self.sink.error_help(
                    p.def_file,
                    p.def_span.clone(),
                    format!("`{}` cannot be a parameter name", p.name),
                    help,
                );
            } else if self.define(
                "parameter",
                p.def_file,
                p.def_span.clone(),
                &p.name,
                &mut seen,
            ) {
                index.insert(&p.name, i);
            }
        }
        let asts: Vec<Option<Ast>> = params
            .iter()
            .map(|p| self.parse_scalar(p.value_file, &p.value))
            .collect();
        let deps = self.dependencies(params, &asts, &index);
        let order = self.dependency_order(params, &deps);
        self.build(params, &asts, &deps, &order)
    }

    /// For each parameter, the parameters its expression uses (`None`: an unknown name).
    fn dependencies(
        &mut self,
        params: &[FlatParam],
        asts: &[Option<Ast>],
        index: &HashMap<&str, usize>,
    ) -> Vec<Option<HashMap<String, usize>>> {
        let mut out = Vec::new();
        for (p, ast) in params.iter().zip(asts) {
            let Some(ast) = ast else {
                out.push(None);
                continue;
            };
            let mut names = Vec::new();
            ast.names(&mut names);
            let mut deps = Some(HashMap::new());
            for (n, span) in names {
                match p.value_scope.resolve(&n, |f| index.contains_key(f)) {
                    Some(full) => {
                        if let Some(d) = deps.as_mut() {
                            d.insert(n, index[full.as_str()]);
                        }
                    }
                    None => {
                        let visible = p.value_scope.visible(index.keys().copied());
                        let e = super::unknown_parameter(&n, span, &visible);
                        self.expr_error(p.value_file, &p.value, &super::scalar_text(&p.value), e);
                        deps = None;
                    }
                }
            }
            out.push(deps);
        }
        out
    }

    /// Depth-first order, dependencies first; cycles are reported once each.
    fn dependency_order(
        &mut self,
        params: &[FlatParam],
        deps: &[Option<HashMap<String, usize>>],
    ) -> Vec<usize> {
        // 0: not visited, 1: on the current path, 2: done.
        let mut state = vec![0u8; params.len()];
        let mut order = Vec::new();
        for start in 0..params.len() {
            let mut path = Vec::new();
            self.visit(start, params, deps, &mut state, &mut path, &mut order);
        }
        order
    }

    fn visit(
        &mut self,
        i: usize,
        params: &[FlatParam],
        deps: &[Option<HashMap<String, usize>>],
        state: &mut [u8],
        path: &mut Vec<usize>,
        order: &mut Vec<usize>,
    ) -> bool {
        match state[i] {
            2 => return true,
            1 => {
                self.report_cycle(i, params, path);
                return false;
            }
            _ => {}
        }
        state[i] = 1;
        path.push(i);
        let mut ok = true;
        let mut ds: Vec<usize> = deps[i].iter().flat_map(|d| d.values().copied()).collect();
        ds.sort_unstable();
        ds.dedup();
        for d in ds {
            ok &= self.visit(d, params, deps, state, path, order);
        }
        path.pop();
        state[i] = 2;
        order.push(i);
        ok
    }

    fn report_cycle(&mut self, i: usize, params: &[FlatParam], path: &[usize]) {
        let from = path.iter().position(|&j| j == i).unwrap_or(0);
        let names: Vec<&str> = path[from..]
            .iter()
            .chain([&i])
            .map(|&j| params[j].name.as_str())
            .collect();
        let p = &params[i];
        let msg = format!(
            "parameter `{}` depends on itself: {}",
            p.name,
            names.join(" -> ")
        );
        let help =
            "break the cycle: give one of these parameters a value that does not use the others";
        self.sink
            .error_help(p.def_file, p.def_span.clone(), msg, help);
    }

    fn build(
        &mut self,
        params: &[FlatParam],
        asts: &[Option<Ast>],
        deps: &[Option<HashMap<String, usize>>],
        order: &[usize],
    ) -> Vec<Parameter> {
        let mut new_id = vec![usize::MAX; params.len()];
        let mut out = Vec::new();
        for &i in order {
            let p = &params[i];
            self.param_ids.insert(p.name.clone(), out.len());
            let (expr, value) = match (&asts[i], &deps[i]) {
                (Some(ast), Some(d)) if d.values().all(|&j| new_id[j] != usize::MAX) => {
                    let expr = ast.lower(&|n| new_id[d[n]]);
                    let value = match ast.eval(&|n| self.values[new_id[d[n]]]) {
                        Ok(v) => v,
                        Err(e) => {
                            self.expr_error(
                                p.value_file,
                                &p.value,
                                &super::scalar_text(&p.value),
                                e,
                            );
                            None
                        }
                    };
                    (expr, value)
                }
                _ => (Expr::Num(0.0), None),
            };
            // assigned after evaluation: a parameter that refers to itself stays unresolved
            new_id[i] = out.len();
            self.values.push(value);
            out.push(Parameter {
                name: p.name.clone(),
                expr,
                runtime: p.runtime,
            });
        }
        out
    }
}
