//! Numeric evaluation of expressions (for validation and tests; generated code never calls it).
//! Iterative over the arena (no recursion), and NaN propagates as in the generated code.

use super::{Graph, Id, Node, Sym};

impl Graph {
    /// Evaluates `roots` with symbol values from `env`.
    pub fn eval(&self, roots: &[Id], env: &dyn Fn(Sym) -> f64) -> Vec<f64> {
        let order = self.reachable(roots);
        let mut val = vec![0.0; order.last().map_or(0, |l| l.index() + 1)];
        for id in order {
            val[id.index()] = match self.node(id) {
                Node::Const(c) => c.get(),
                Node::Sym(s) => env(*s),
                Node::Add(c, ts) => ts
                    .iter()
                    .fold(c.get(), |acc, (t, k)| acc + k.get() * val[t.index()]),
                Node::Mul(c, fs) => fs.iter().fold(c.get(), |acc, (b, e)| match *e {
                    e if e > 0 => acc * val[b.index()].powi(e),
                    e => acc / val[b.index()].powi(-e),
                }),
                Node::Call(f, a) => f.apply(val[a.index()]),
                Node::Atan2(y, x) => val[y.index()].atan2(val[x.index()]),
                Node::Pow(a, b) => val[a.index()].powf(val[b.index()]),
            };
        }
        roots.iter().map(|r| val[r.index()]).collect()
    }

    /// Evaluates one expression.
    pub fn eval1(&self, root: Id, env: &dyn Fn(Sym) -> f64) -> f64 {
        self.eval(&[root], env)[0]
    }
}
