//! Human-readable infix rendering of an expression (for diagnostics and tests).

use super::{Graph, Id, Node, Sym};
use std::fmt::Write;

/// A pending piece of output: a node to render or literal text.
enum Piece {
    Node(Id),
    Text(String),
}

impl Graph {
    /// Renders `id` as infix text, naming symbols with `name`. Shared nodes are printed in full.
    /// Iterative (an explicit stack), so a DAG as deep as the arena is long renders too.
    pub fn render(&self, id: Id, name: &dyn Fn(Sym) -> String) -> String {
        let mut out = String::new();
        let mut stack = vec![Piece::Node(id)];
        while let Some(piece) = stack.pop() {
            match piece {
                Piece::Text(t) => out.push_str(&t),
                Piece::Node(id) => {
                    let mut pieces = Vec::new();
                    self.pieces(id, name, &mut out, &mut pieces);
                    stack.extend(pieces.into_iter().rev());
                }
            }
        }
        out
    }

    /// Writes the leaf text of `id` to `out`, or the pieces of an inner node (in order) to `p`.
    fn pieces(&self, id: Id, name: &dyn Fn(Sym) -> String, out: &mut String, p: &mut Vec<Piece>) {
        let text = |s: &str| Piece::Text(s.to_string());
        match self.node(id) {
            Node::Const(c) => {
                let _ = write!(out, "{:?}", c.get());
            }
            Node::Sym(s) => out.push_str(&name(*s)),
            Node::Add(c, ts) => {
                let mut head = String::from("(");
                let mut first = true;
                if c.get() != 0.0 {
                    let _ = write!(head, "{:?}", c.get());
                    first = false;
                }
                p.push(Piece::Text(head));
                for (t, k) in ts.iter() {
                    let k = k.get();
                    let mut s = String::new();
                    if !first || k < 0.0 {
                        s.push_str(if k < 0.0 { " - " } else { " + " });
                    }
                    first = false;
                    if k.abs() != 1.0 {
                        let _ = write!(s, "{:?}*", k.abs());
                    }
                    p.push(Piece::Text(s));
                    p.push(Piece::Node(*t));
                }
                p.push(text(")"));
            }
            Node::Mul(c, fs) => {
                let mut head = String::from("(");
                let mut first = true;
                if c.get() != 1.0 {
                    let _ = write!(head, "{:?}", c.get());
                    first = false;
                }
                p.push(Piece::Text(head));
                for (b, e) in fs.iter() {
                    if !first {
                        p.push(text("*"));
                    }
                    first = false;
                    p.push(Piece::Node(*b));
                    if *e != 1 {
                        p.push(Piece::Text(format!("^{e}")));
                    }
                }
                p.push(text(")"));
            }
            Node::Call(f, a) => {
                p.push(Piece::Text(format!("{}(", f.name())));
                p.push(Piece::Node(*a));
                p.push(text(")"));
            }
            Node::Atan2(y, x) => {
                p.extend([
                    text("atan2("),
                    Piece::Node(*y),
                    text(", "),
                    Piece::Node(*x),
                    text(")"),
                ]);
            }
            Node::Pow(a, b) => {
                p.extend([Piece::Node(*a), text("^"), Piece::Node(*b)]);
            }
        }
    }
}
