//! Index of the centre line for the full projection ([`super::Track::project`]).
//!
//! The line is cut, in arc-length order, into pieces of at most [`PIECE_LENGTH`] and
//! [`PIECE_TURN`] of heading (plus the continuation past the end,
//! [`super::PROJECTION_END_EXTENSION`] long), and a balanced binary
//! tree is built over the pieces: a node covers a contiguous arc-length range and carries a
//! circle holding every point of it. A piece of arc length L lies within L/2 of its middle point
//! (the centre line is parametrised by arc length), and a node's circle holds its two
//! children's. A projection descends the tree nearer child first and skips every node whose
//! circle lies farther from the point than the best foot found so far: for a point beside the
//! line it solves one or two pieces and tests O(log n) circles, where scanning every segment
//! costs O(n). The result is the same nearest foot the scan finds.

use super::{PROJECTION_END_EXTENSION, Segment, foot_on_segment};
use nalgebra::Vector2;

/// Longest piece of centre line under one leaf (m): short against the 50 m radius (0.4 rad of
/// heading), so a leaf's circle hugs its piece, and long enough that a wheel's projection
/// solves one or two pieces.
pub(crate) const PIECE_LENGTH: f64 = 20.0;
/// Largest heading change over one piece (rad): well under half a turn, so the foot on an arc
/// piece is one angle without unwrapping (tighter curves than 40 m radius get shorter pieces).
pub(crate) const PIECE_TURN: f64 = 0.5;

/// Slack on every bounding radius (m), so rounding cannot prune a piece that holds the foot.
const BOUND_SLACK: f64 = 1e-9;

/// A range `[lower, upper]` of the parameter sigma of one segment.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    segment: Segment,
    lower: f64,
    upper: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Children {
    Leaf(usize),
    Inner(usize, usize),
}

/// A node of the tree: a circle holding its arc-length range, and what lies under it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Node {
    centre: Vector2<f64>,
    radius: f64,
    children: Children,
}

impl Node {
    /// A lower bound of the distance from `point` to anything under the node.
    fn distance_bound(&self, point: &Vector2<f64>) -> f64 {
        (point - self.centre).norm() - self.radius
    }
}

/// The pieces and the tree over them (the root is the last node).
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct SegmentIndex {
    pieces: Vec<Piece>,
    nodes: Vec<Node>,
}

impl SegmentIndex {
    /// Index `segments` (in arc-length order, at least one).
    pub(crate) fn new(segments: &[Segment]) -> Self {
        let mut pieces = Vec::new();
        for segment in segments {
            split(segment, 0.0, segment.length, &mut pieces);
        }
        if let Some(last) = segments.last() {
            // Past the end: the last segment continued as `Track::local` continues it (a final
            // transition goes on at its end curvature).
            match last.continuation() {
                Some(arc) => split(&arc, 0.0, PROJECTION_END_EXTENSION, &mut pieces),
                None => split(
                    last,
                    last.length,
                    last.length + PROJECTION_END_EXTENSION,
                    &mut pieces,
                ),
            }
        }
        let mut index = SegmentIndex {
            pieces,
            nodes: Vec::new(),
        };
        if !index.pieces.is_empty() {
            index.build(0, index.pieces.len());
        }
        index
    }

    /// Build the subtree over pieces `[first, end)`; returns its node's index.
    fn build(&mut self, first: usize, end: usize) -> usize {
        let node = if end - first == 1 {
            let piece = &self.pieces[first];
            let middle = 0.5 * (piece.lower + piece.upper);
            Node {
                centre: piece.segment.position_at(middle),
                radius: 0.5 * (piece.upper - piece.lower) + BOUND_SLACK,
                children: Children::Leaf(first),
            }
        } else {
            let split = first + (end - first) / 2;
            let (left, right) = (self.build(first, split), self.build(split, end));
            let (centre, radius) = enclosing_circle(&self.nodes[left], &self.nodes[right]);
            Node {
                centre,
                radius,
                children: Children::Inner(left, right),
            }
        };
        self.nodes.push(node);
        self.nodes.len() - 1
    }

    /// The nearest foot on the indexed pieces if nearer than `best` = (distance, arc length);
    /// otherwise `best`.
    pub(crate) fn nearest(&self, point: &Vector2<f64>, best: (f64, f64)) -> (f64, f64) {
        self.search(point, best).best
    }

    /// The search itself, with its count of pieces solved (the cost that pruning saves).
    fn search<'a>(&self, point: &'a Vector2<f64>, best: (f64, f64)) -> Search<'a> {
        let mut search = Search {
            point,
            best,
            solved: 0,
        };
        if let Some(root) = self.nodes.len().checked_sub(1) {
            self.visit(root, &mut search);
        }
        search
    }

    fn visit(&self, node: usize, search: &mut Search) {
        match self.nodes[node].children {
            Children::Leaf(index) => {
                let piece = &self.pieces[index];
                let point = search.point;
                let sigma = foot_on_segment(&piece.segment, point, piece.lower, piece.upper);
                let distance = (piece.segment.position_at(sigma) - point).norm();
                search.solved += 1;
                if distance < search.best.0 {
                    search.best = (distance, piece.segment.start_s + sigma);
                }
            }
            Children::Inner(left, right) => {
                let (bound_left, bound_right) = (
                    self.nodes[left].distance_bound(search.point),
                    self.nodes[right].distance_bound(search.point),
                );
                // Nearer first: its foot, once found, prunes the other more often.
                let order = if bound_left <= bound_right {
                    [(left, bound_left), (right, bound_right)]
                } else {
                    [(right, bound_right), (left, bound_left)]
                };
                for (child, bound) in order {
                    if bound < search.best.0 {
                        self.visit(child, search);
                    }
                }
            }
        }
    }
}

/// A projection in progress: the point, the best foot so far (distance, arc length), and how
/// many pieces have been solved.
struct Search<'a> {
    point: &'a Vector2<f64>,
    best: (f64, f64),
    solved: usize,
}

/// Cut `[lower, upper]` of a segment into equal pieces of at most [`PIECE_LENGTH`] and
/// [`PIECE_TURN`] (the curvature is linear along a segment, so its largest magnitude is at an
/// end).
fn split(segment: &Segment, lower: f64, upper: f64, pieces: &mut Vec<Piece>) {
    let length = upper - lower;
    let curvature = segment
        .curvature_at(lower)
        .abs()
        .max(segment.curvature_at(upper).abs());
    let count = (length / PIECE_LENGTH)
        .max(curvature * length / PIECE_TURN)
        .ceil()
        .max(1.0);
    let step = length / count;
    for k in 0..count as usize {
        pieces.push(Piece {
            segment: *segment,
            lower: lower + k as f64 * step,
            upper: lower + (k + 1) as f64 * step,
        });
    }
}

/// The smallest circle holding the circles of two nodes.
fn enclosing_circle(a: &Node, b: &Node) -> (Vector2<f64>, f64) {
    let distance = (b.centre - a.centre).norm();
    if distance + b.radius <= a.radius {
        return (a.centre, a.radius);
    }
    if distance + a.radius <= b.radius {
        return (b.centre, b.radius);
    }
    let radius = 0.5 * (distance + a.radius + b.radius);
    let centre = a.centre + (b.centre - a.centre) * ((radius - a.radius) / distance);
    (centre, radius + BOUND_SLACK)
}

#[cfg(test)]
mod tests {
    use super::super::Track;
    use super::{BOUND_SLACK, Children, Node, enclosing_circle};
    use nalgebra::Vector2;

    /// The enclosing circle holds both circles, touches them on the far sides (so it is the
    /// smallest one) when neither holds the other, and is the larger one when it does.
    #[test]
    fn enclosing_circle_holds_both_and_is_the_smallest() {
        let node = |x: f64, y: f64, radius: f64| Node {
            centre: Vector2::new(x, y),
            radius,
            children: Children::Leaf(0),
        };
        let holds =
            |(c, r): (Vector2<f64>, f64), n: &Node| (n.centre - c).norm() + n.radius <= r + 1e-12;
        for (a, b) in [
            (node(0.0, 0.0, 1.0), node(3.0, 4.0, 2.0)),
            (node(-2.0, 1.0, 0.5), node(1.0, 1.0, 0.25)),
            (node(5.0, -3.0, 3.0), node(5.5, -3.0, 0.5)), // b inside a
            (node(0.0, 0.0, 0.2), node(0.1, 0.0, 2.0)),   // a inside b
        ] {
            for (first, second) in [(&a, &b), (&b, &a)] {
                let circle = enclosing_circle(first, second);
                assert!(holds(circle, first) && holds(circle, second), "{circle:?}");
                let distance = (second.centre - first.centre).norm();
                let inside =
                    distance + second.radius.min(first.radius) <= second.radius.max(first.radius);
                let expected = if inside {
                    first.radius.max(second.radius)
                } else {
                    0.5 * (distance + first.radius + second.radius) + BOUND_SLACK
                };
                assert!(
                    (circle.1 - expected).abs() < 1e-12,
                    "{} vs {expected}",
                    circle.1
                );
            }
        }
    }

    /// The index prunes: beside a 400-segment line (701 pieces) a projection solves at most two
    /// pieces, where the scan solved every segment. Counted, not timed.
    #[test]
    fn a_point_beside_the_line_solves_few_pieces() {
        let track = Track::synthetic_line(100);
        assert_eq!(track.index.pieces.len(), 701);
        let mut most = 0;
        for k in 0..600 {
            let s = 0.1 + 20.0 * k as f64;
            for offset in [-1.0, 0.0, 0.75] {
                let frame = track.frame(s);
                let point = (frame.position + offset * frame.lateral).xy();
                let search = track.index.search(&point, (f64::INFINITY, 0.0));
                assert!((search.best.1 - s).abs() < 1e-9, "s {s}: {}", search.best.1);
                most = most.max(search.solved);
            }
        }
        assert!(most <= 2, "{most} pieces solved");
        // In the middle of a piece (the straights' 20 m pieces) the nearer-first descent solves
        // that piece alone: every other circle lies farther than the foot found.
        for k in 0..100 {
            for middle in [10.0, 30.0, 50.0] {
                let frame = track.frame(120.0 * k as f64 + middle);
                for offset in [-1.0, 0.0, 0.75] {
                    let point = (frame.position + offset * frame.lateral).xy();
                    let search = track.index.search(&point, (f64::INFINITY, 0.0));
                    assert_eq!(
                        search.solved, 1,
                        "section {k} at {middle} m, offset {offset}"
                    );
                }
            }
        }
    }
}
