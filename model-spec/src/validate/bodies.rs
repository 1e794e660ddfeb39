//! Bodies, their joints and the coordinates the joints define.

use super::Ctx;
use super::inertia::check_inertia;
use crate::diagnostic::{FileId, hint};
use crate::include::{Bound, Item, Scope};
use crate::model::*;
use crate::raw;
use std::collections::HashMap;
use std::rc::Rc;

/// Where a body's parent chain leads.
#[derive(Clone, Copy, PartialEq)]
enum Reach {
    Unknown,
    Ground,
    /// Behind an unknown parent (already reported).
    Orphan,
    /// In or behind a parent cycle.
    Cycle,
}

impl Ctx<'_> {
    pub fn bodies(
        &mut self,
        top: FileId,
        items: &[Item<raw::Body>],
        bound_scopes: &[Rc<Scope>],
    ) -> (Vec<Body>, Vec<Coordinate>) {
        if items.is_empty() {
            let help = "add a body: [[body]] name = \"link1\" parent = \"ground\" ...";
            self.sink
                .error_help(top, 0..0, "the model has no bodies", help);
        }
        let names = self.body_names(items);
        self.bind_bodies(items, &names, bound_scopes);
        let parents = self.parents(items, &names);
        let reach = self.reach(items, &parents);
        let order = topological(&parents, &reach);
        for (k, &i) in order.iter().enumerate() {
            let b = &items[i];
            self.body_ids
                .insert(b.scope.define(b.raw.get_ref().name.get_ref()), k);
        }
        let mut new_id = vec![None; items.len()];
        for (k, &i) in order.iter().enumerate() {
            new_id[i] = Some(k);
        }
        let mut coords = Vec::new();
        let mut seen = HashMap::new();
        let mut bodies = Vec::new();
        for (k, &i) in order.iter().enumerate() {
            let parent = parents[i].flatten().and_then(|p| new_id[p]);
            bodies.push(self.body(&items[i], parent, k, &mut coords, &mut seen));
        }
        // Bodies cut off from the ground are still checked, so their errors show now.
        let mut scratch = Vec::new();
        for (item, _) in items.iter().zip(&new_id).filter(|(_, id)| id.is_none()) {
            self.broken_bodies
                .insert(item.scope.define(item.raw.get_ref().name.get_ref()));
            self.body(item, None, 0, &mut scratch, &mut seen);
        }
        (bodies, coords)
    }

    fn body_names(&mut self, items: &[Item<raw::Body>]) -> HashMap<String, usize> {
        let mut seen = HashMap::new();
        let mut names = HashMap::new();
        for (i, b) in items.iter().enumerate() {
            let name = &b.raw.get_ref().name;
            let full = b.scope.define(name.get_ref());
            if name.get_ref() == "ground" {
                let help = "\"ground\" is the fixed base; give the body another name";
                self.sink
                    .error_help(b.file, name.span(), "`ground` is reserved", help);
            } else if self.define("body", b.file, name.span(), &full, &mut seen) {
                names.insert(full, i);
            }
        }
        names
    }

    /// Resolves every binding of an include's `bodies = { ... }` once, outer includes first (a
    /// binding may name a body that an outer include bound). Errors at the binding: the name
    /// is `ground` or a body the part defines itself, the body is unknown in the including file,
    /// or it is a body of the part being included.
    fn bind_bodies(
        &mut self,
        items: &[Item<raw::Body>],
        names: &HashMap<String, usize>,
        bound_scopes: &[Rc<Scope>],
    ) {
        for scope in bound_scopes {
            let outer = scope
                .outer
                .as_deref()
                .expect("an include's scope has an outer one");
            for b in &scope.bodies {
                let key = b.key.get_ref();
                let target = b.target.get_ref();
                let part = self.sources.name(b.part).to_string();
                let bound = if key == "ground" {
                    let help = "\"ground\" is the fixed base of every model; bind the names of bodies the part refers to";
                    self.sink
                        .error_help(b.file, b.key.span(), "`ground` cannot be bound", help);
                    Bound::Broken
                } else if names.contains_key(&scope.define(key)) {
                    let help = format!(
                        "a binding replaces a body that the part refers to but does not define; \
                         `{key}` is the part's own body `{}`",
                        scope.define(key)
                    );
                    self.sink.error_help(
                        b.file,
                        b.key.span(),
                        format!("the part `{part}` defines the body `{key}` itself"),
                        help,
                    );
                    b.used.set(true); // reported: not again as unused
                    Bound::Broken
                } else if target == "ground" {
                    Bound::Ground
                } else {
                    match outer.resolve_body(target, |f| names.contains_key(f)) {
                        Some(Bound::Body(full)) if items[names[&full]].scope.within(scope) => {
                            let help = format!(
                                "bind a body outside the part (here `{full}` is one of the part's own \
                                 bodies, as included here): a part hangs from and acts on bodies \
                                 of the file that includes it"
                            );
                            self.sink.error_help(
                                b.file,
                                b.target.span(),
                                format!("`{target}` is a body of the part `{part}` being included"),
                                help,
                            );
                            Bound::Broken
                        }
                        Some(bound) => bound,
                        None => {
                            let mut visible = outer.visible(names.keys().map(|k| k.as_str()));
                            visible.push("ground".into());
                            let help = hint(target, visible.iter().map(|s| s.as_str())).or_else(|| {
                                Some("a binding names a body of the including file (or \"ground\")".into())
                            });
                            self.sink.error_opt_help(
                                b.file,
                                b.target.span(),
                                format!("unknown body `{target}`"),
                                help,
                            );
                            Bound::Broken
                        }
                    }
                };
                *b.resolved.borrow_mut() = Some(bound);
            }
        }
    }

    /// A binding that no reference of the part went through: the part has no such reference.
    pub fn unused_bindings(&mut self, bound_scopes: &[Rc<Scope>]) {
        for scope in bound_scopes {
            for b in scope
                .bodies
                .iter()
                .filter(|b| !b.used.get() && b.key.get_ref() != "ground")
            {
                let part = self.sources.name(b.part).to_string();
                let help = "an include binds the bodies a part refers to and does not define: the \
                            parents of its bodies and the bodies of its sensors, forces and constraints";
                self.sink.error_help(
                    b.file,
                    b.key.span(),
                    format!("the part `{part}` refers to no body `{}`", b.key.get_ref()),
                    help,
                );
            }
        }
    }

    /// Parent of each body: `Some(None)` ground, `Some(Some(i))` body i, `None` unknown.
    fn parents(
        &mut self,
        items: &[Item<raw::Body>],
        names: &HashMap<String, usize>,
    ) -> Vec<Option<Option<usize>>> {
        let mut out = Vec::new();
        for b in items {
            let parent = &b.raw.get_ref().parent;
            let p = parent.get_ref();
            if p == "ground" {
                out.push(Some(None));
            } else if let Some(bound) = b.scope.resolve_body(p, |f| names.contains_key(f)) {
                out.push(match bound {
                    Bound::Body(full) => Some(Some(names[&full])),
                    Bound::Ground => Some(None),
                    // The binding's error is reported; the body is cut off like an orphan.
                    Bound::Broken => None,
                });
            } else {
                let mut visible = b.scope.visible(names.keys().map(|k| k.as_str()));
                visible.push("ground".into());
                let help = hint(p, visible.iter().map(|s| s.as_str())).or_else(|| {
                    Some("the parent is \"ground\" or the name of another [[body]]".into())
                });
                self.sink.error_opt_help(
                    b.file,
                    parent.span(),
                    format!("unknown parent body `{p}`"),
                    help,
                );
                out.push(None);
            }
        }
        out
    }

    /// Follows every parent chain; reports cycles and the bodies cut off from the ground
    /// by a cycle (a body behind an unknown parent was reported with that parent).
    fn reach(
        &mut self,
        items: &[Item<raw::Body>],
        parents: &[Option<Option<usize>>],
    ) -> Vec<Reach> {
        let mut reach = vec![Reach::Unknown; items.len()];
        let mut in_cycle = vec![false; items.len()];
        for start in 0..items.len() {
            let mut path = Vec::new();
            let mut cur = start;
            let end = loop {
                if reach[cur] != Reach::Unknown {
                    break reach[cur];
                }
                if let Some(k) = path.iter().position(|&j| j == cur) {
                    self.report_parent_cycle(items, &path[k..]);
                    path[k..].iter().for_each(|&j| in_cycle[j] = true);
                    break Reach::Cycle;
                }
                path.push(cur);
                match parents[cur] {
                    Some(None) => break Reach::Ground,
                    Some(Some(p)) => cur = p,
                    None => break Reach::Orphan,
                }
            };
            for &j in &path {
                reach[j] = end;
                if end == Reach::Cycle && !in_cycle[j] {
                    let b = &items[j];
                    let name = b.raw.get_ref().name.get_ref();
                    let msg = format!(
                        "body `{name}` has no path to the ground: its ancestors form a parent cycle"
                    );
                    let help = "every chain of parents must end at \"ground\"";
                    self.sink
                        .error_help(b.file, b.raw.get_ref().parent.span(), msg, help);
                }
            }
        }
        reach
    }

    fn report_parent_cycle(&mut self, items: &[Item<raw::Body>], cycle: &[usize]) {
        let names: Vec<&str> = cycle
            .iter()
            .chain(&cycle[..1])
            .map(|&j| items[j].raw.get_ref().name.get_ref().as_str())
            .collect();
        let b = &items[cycle[0]];
        let msg = format!("parent cycle: {}", names.join(" -> "));
        let help =
            "bodies form a tree rooted at \"ground\": one of these bodies needs another parent";
        self.sink
            .error_help(b.file, b.raw.get_ref().parent.span(), msg, help);
    }

    fn body(
        &mut self,
        item: &Item<raw::Body>,
        parent: Option<BodyId>,
        id: BodyId,
        coords: &mut Vec<Coordinate>,
        seen: &mut HashMap<String, (FileId, std::ops::Range<usize>)>,
    ) -> Body {
        let (file, scope) = (item.file, &*item.scope);
        let b = item.raw.get_ref();
        let name = scope.define(b.name.get_ref());
        let (mass, mass_value) = self.scalar_or(file, scope, b.mass.as_ref(), 0.0);
        if let (Some(m), Some(s)) = (mass_value, &b.mass)
            && m < 0.0
        {
            let help = "a mass is >= 0 (0 for a massless intermediate frame)";
            let msg = format!("negative mass {m} of body `{name}`");
            self.sink.error_help(file, s.span(), msg, help);
        }
        let com = self.vec3(file, scope, b.com.as_ref());
        let inertia = self.inertia(item, mass_value);
        let joint = self.joint(item, id, coords, seen);
        Body {
            name,
            parent,
            mass,
            com,
            inertia,
            joint,
        }
    }

    fn inertia(&mut self, item: &Item<raw::Body>, mass: Option<f64>) -> Inertia {
        let (file, scope) = (item.file, &*item.scope);
        let Some(raw) = &item.raw.get_ref().inertia else {
            let z = || Expr::Num(0.0);
            return Inertia {
                ixx: z(),
                iyy: z(),
                izz: z(),
                ixy: z(),
                ixz: z(),
                iyz: z(),
            };
        };
        let r = raw.get_ref();
        let mut v = [None; 6];
        let mut e: Vec<Expr> = Vec::new();
        for (k, f) in [&r.ixx, &r.iyy, &r.izz, &r.ixy, &r.ixz, &r.iyz]
            .into_iter()
            .enumerate()
        {
            let (x, val) = self.scalar_or(file, scope, f.as_ref(), 0.0);
            v[k] = val;
            e.push(x);
        }
        if let (Some(m), [Some(a), Some(b), Some(c), Some(d), Some(f), Some(g)]) = (mass, v)
            && let Err((msg, help)) = check_inertia(m, [a, b, c, d, f, g])
        {
            self.sink.error_help(file, raw.span(), msg, help);
        }
        let mut e = e.into_iter();
        let mut n = || e.next().unwrap_or(Expr::Num(0.0));
        Inertia {
            ixx: n(),
            iyy: n(),
            izz: n(),
            ixy: n(),
            ixz: n(),
            iyz: n(),
        }
    }

    fn joint(
        &mut self,
        item: &Item<raw::Body>,
        body: BodyId,
        coords: &mut Vec<Coordinate>,
        seen: &mut HashMap<String, (FileId, std::ops::Range<usize>)>,
    ) -> Joint {
        let (file, scope) = (item.file, &*item.scope);
        let Some(j) = &item.raw.get_ref().joint else {
            return Joint {
                offset: Placement::identity(),
                motions: vec![],
            };
        };
        let j = j.get_ref();
        if let Some(kind) = &j.kind {
            if kind.get_ref() != "weld" {
                let help =
                    "only \"weld\" is a joint type; other joints are given by their `motions`";
                self.sink.error_help(
                    file,
                    kind.span(),
                    format!("unknown joint type `{}`", kind.get_ref()),
                    help,
                );
            } else if !j.motions.is_empty() {
                self.sink.error_help(
                    file,
                    kind.span(),
                    "a weld joint has no motions",
                    "remove `type = \"weld\"` or the motions",
                );
            }
        }
        let offset = self.placement(file, scope, j.position.as_ref(), &j.rotation);
        let mut motions = Vec::new();
        for m in &j.motions {
            let Some((kind, axis)) = self.motion_kind(file, m) else {
                continue;
            };
            let c = &m.get_ref().coordinate;
            let full = scope.define(c.get_ref());
            if !self.define("coordinate", file, c.span(), &full, seen) {
                continue;
            }
            let id = coords.len();
            self.coord_ids.insert(full.clone(), id);
            coords.push(Coordinate {
                name: full,
                driven: m.get_ref().driven.unwrap_or(false),
                body,
            });
            motions.push(Motion {
                kind,
                axis,
                coordinate: id,
            });
        }
        Joint { offset, motions }
    }

    fn motion_kind(&mut self, file: FileId, m: &raw::S<raw::Motion>) -> Option<(MotionKind, Axis)> {
        let r = m.get_ref();
        match (&r.rotate, &r.translate) {
            (Some(a), None) => Some((MotionKind::Rotation, self.axis(file, a))),
            (None, Some(a)) => Some((MotionKind::Translation, self.axis(file, a))),
            (Some(_), Some(_)) => {
                let help = "split it into two motions, each with its own coordinate";
                self.sink.error_help(
                    file,
                    m.span(),
                    "a motion either rotates or translates, not both",
                    help,
                );
                None
            }
            (None, None) => {
                let help = "write { rotate = \"z\", coordinate = \"q1\" } or { translate = \"x\", coordinate = \"s\" }";
                self.sink.error_help(
                    file,
                    m.span(),
                    "a motion needs `rotate` or `translate`",
                    help,
                );
                None
            }
        }
    }
}

/// Bodies that reach the ground, each after its parent, otherwise in file order.
fn topological(parents: &[Option<Option<usize>>], reach: &[Reach]) -> Vec<usize> {
    let mut placed = vec![false; parents.len()];
    let mut order = Vec::new();
    for (start, _) in reach
        .iter()
        .enumerate()
        .filter(|(_, r)| **r == Reach::Ground)
    {
        let mut chain = Vec::new();
        let mut cur = Some(start);
        while let Some(i) = cur.filter(|&i| !placed[i]) {
            chain.push(i);
            cur = parents[i].flatten();
        }
        for &i in chain.iter().rev() {
            placed[i] = true;
            order.push(i);
        }
    }
    order
}
