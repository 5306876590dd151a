//! The circuit graph of a guideway unit: nodes, directed branches, node incidence and a cycle
//! basis (the independent meshes).
//!
//! Branch `b` runs from node `from(b)` to node `to(b)` (its current is positive in that
//! direction; `from = to` is a branch closed on itself, e.g. a single coil). The **incidence**
//! matrix `A` (nodes × branches) has `A[n, b] = +1` where `b` leaves `n`, `-1` where it enters
//! (0 for a branch closed on itself). Kirchhoff's current law for branch currents `i_b` is
//! `A i_b = 0`.
//!
//! A **cycle basis** `C` (branches × meshes) has one column per independent mesh:
//! `C[b, m] = +1` if mesh `m` runs through branch `b` in the branch's direction, `-1` against it,
//! 0 if not through it. Branch currents `i_b = C i_m` from mesh currents `i_m` satisfy the
//! current law for every `i_m` exactly when `A C = 0`; the meshes are independent when `C` has
//! full column rank. The number of meshes is `branches − nodes + components` (the cyclomatic
//! number; an isolated node is a component of its own).
//!
//! The default basis ([`Topology::fundamental_basis`]) is that of a spanning forest: branches
//! are offered to the forest **in the order given** and join it when they connect two parts
//! not yet connected (Kruskal, union-find); every other branch (a chord) closes one mesh, in
//! branch order: the chord in its own direction, back through the forest's path. Each chord
//! lies in its own mesh only, so the basis has full rank. Listing first the branches that
//! should carry no mesh of their own chooses the basis; any other basis can be given
//! explicitly ([`Topology::check_basis`]).

use faer::Mat;
use std::collections::VecDeque;

/// Directed branches between numbered nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct Topology {
    /// Number of nodes.
    pub nodes: usize,
    /// `(from, to)` node of each branch.
    pub branches: Vec<(usize, usize)>,
}

/// A graph or a basis that cannot describe a circuit.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TopologyError {
    /// A branch names a node that does not exist.
    #[error("branch {branch} joins node {node}, but there are only {nodes} nodes")]
    MissingNode {
        /// The branch.
        branch: usize,
        /// The node it names.
        node: usize,
        /// Number of nodes.
        nodes: usize,
    },
    /// The graph has no closed path: no current can flow.
    #[error("the network has no mesh (no closed path through its branches)")]
    NoMesh,
    /// A given basis does not have the graph's shape.
    #[error("the cycle basis has {rows} x {cols} entries, expected {branches} branches x {meshes} meshes")]
    BasisShape {
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
        /// Branches of the graph.
        branches: usize,
        /// Meshes of the graph.
        meshes: usize,
    },
    /// A column of a given basis is not a closed path (current law violated at a node).
    #[error("mesh {mesh} is not closed: it breaks Kirchhoff's current law at node {node}")]
    NotClosed {
        /// The mesh.
        mesh: usize,
        /// The node.
        node: usize,
    },
    /// The columns of a given basis are dependent.
    #[error("the meshes are not independent (cycle basis of rank {rank} < {meshes})")]
    Dependent {
        /// Rank found.
        rank: usize,
        /// Meshes expected.
        meshes: usize,
    },
}

impl Topology {
    /// Graph with `nodes` nodes and the branches `(from, to)`; every node index must exist.
    pub fn new(nodes: usize, branches: Vec<(usize, usize)>) -> Result<Topology, TopologyError> {
        for (b, &(f, t)) in branches.iter().enumerate() {
            for node in [f, t] {
                if node >= nodes {
                    return Err(TopologyError::MissingNode {
                        branch: b,
                        node,
                        nodes,
                    });
                }
            }
        }
        Ok(Topology { nodes, branches })
    }

    /// Number of branches.
    pub fn n_branches(&self) -> usize {
        self.branches.len()
    }

    /// Node incidence matrix `A` (nodes × branches), module docs.
    pub fn incidence(&self) -> Mat<f64> {
        let mut a = Mat::zeros(self.nodes, self.n_branches());
        for (b, &(f, t)) in self.branches.iter().enumerate() {
            if f != t {
                a[(f, b)] = 1.0;
                a[(t, b)] = -1.0;
            }
        }
        a
    }

    /// Number of connected components (isolated nodes count).
    pub fn components(&self) -> usize {
        let mut uf = UnionFind::new(self.nodes);
        self.branches.iter().for_each(|&(f, t)| {
            uf.union(f, t);
        });
        (0..self.nodes).filter(|&n| uf.find(n) == n).count()
    }

    /// Number of independent meshes, `branches − nodes + components`.
    pub fn n_meshes(&self) -> usize {
        self.n_branches() + self.components() - self.nodes
    }

    /// Branches of the spanning forest, offered in branch order (module docs).
    pub fn spanning_forest(&self) -> Vec<bool> {
        let mut uf = UnionFind::new(self.nodes);
        self.branches.iter().map(|&(f, t)| uf.union(f, t)).collect()
    }

    /// The fundamental cycle basis of the spanning forest (branches × meshes), module docs;
    /// [`TopologyError::NoMesh`] if the graph has no closed path.
    pub fn fundamental_basis(&self) -> Result<Mat<f64>, TopologyError> {
        let in_tree = self.spanning_forest();
        let chords: Vec<usize> = (0..self.n_branches()).filter(|&b| !in_tree[b]).collect();
        if chords.is_empty() {
            return Err(TopologyError::NoMesh);
        }
        // Forest adjacency: (neighbour, branch, sign of walking from here to there).
        let mut adj = vec![Vec::new(); self.nodes];
        for (b, &(f, t)) in self.branches.iter().enumerate() {
            if in_tree[b] {
                adj[f].push((t, b, 1.0));
                adj[t].push((f, b, -1.0));
            }
        }
        let mut c = Mat::zeros(self.n_branches(), chords.len());
        for (m, &chord) in chords.iter().enumerate() {
            let (f, t) = self.branches[chord];
            c[(chord, m)] = 1.0;
            // Back from `t` to `f` through the forest.
            for (b, sign) in tree_path(&adj, t, f) {
                c[(b, m)] += sign;
            }
        }
        Ok(c)
    }

    /// Check a given cycle basis: shape branches × meshes, `A C = 0` (exactly: entries are
    /// small integers) and full column rank.
    pub fn check_basis(&self, c: &Mat<f64>) -> Result<(), TopologyError> {
        let meshes = self.n_meshes();
        if meshes == 0 {
            return Err(TopologyError::NoMesh);
        }
        if c.nrows() != self.n_branches() || c.ncols() != meshes {
            return Err(TopologyError::BasisShape {
                rows: c.nrows(),
                cols: c.ncols(),
                branches: self.n_branches(),
                meshes,
            });
        }
        let ac = &self.incidence() * c;
        for mesh in 0..meshes {
            if let Some(node) = (0..self.nodes).find(|&n| ac[(n, mesh)] != 0.0) {
                return Err(TopologyError::NotClosed { mesh, node });
            }
        }
        let rank = rank(c);
        if rank < meshes {
            return Err(TopologyError::Dependent { rank, meshes });
        }
        Ok(())
    }
}

/// Singular values above this count towards the rank of a cycle basis (its entries are small
/// integers, so its non-zero singular values are of order one).
pub const RANK_TOLERANCE: f64 = 1e-9;

/// Numerical rank of `c`: its singular values above [`RANK_TOLERANCE`] (0 if the SVD fails).
pub fn rank(c: &Mat<f64>) -> usize {
    c.singular_values()
        .map_or(0, |s| s.iter().filter(|&&v| v > RANK_TOLERANCE).count())
}

/// The forest path from `start` to `goal` as `(branch, sign)` (sign +1 when walked in the
/// branch's direction); breadth-first search on the forest adjacency.
fn tree_path(adj: &[Vec<(usize, usize, f64)>], start: usize, goal: usize) -> Vec<(usize, f64)> {
    let mut came: Vec<Option<(usize, usize, f64)>> = vec![None; adj.len()];
    let mut seen = vec![false; adj.len()];
    let mut queue = VecDeque::from([start]);
    seen[start] = true;
    while let Some(n) = queue.pop_front() {
        if n == goal {
            break;
        }
        for &(next, b, s) in &adj[n] {
            if !seen[next] {
                seen[next] = true;
                came[next] = Some((n, b, s));
                queue.push_back(next);
            }
        }
    }
    let mut path = Vec::new();
    let mut n = goal;
    while let Some((prev, b, s)) = came[n] {
        path.push((b, s));
        n = prev;
    }
    path.reverse();
    path
}

/// Disjoint sets of nodes.
struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    fn new(n: usize) -> UnionFind {
        UnionFind {
            parent: (0..n).collect(),
        }
    }

    fn find(&mut self, mut n: usize) -> usize {
        while self.parent[n] != n {
            self.parent[n] = self.parent[self.parent[n]];
            n = self.parent[n];
        }
        n
    }

    /// Join the sets of `a` and `b`; true if they were apart.
    fn union(&mut self, a: usize, b: usize) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        self.parent[ra] = rb;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(t: &Topology) {
        let c = t.fundamental_basis().unwrap();
        assert_eq!(c.ncols(), t.n_meshes());
        assert_eq!(
            c.ncols() as i64,
            t.n_branches() as i64 - t.nodes as i64 + t.components() as i64
        );
        assert_eq!(rank(&c), c.ncols());
        assert_eq!((&t.incidence() * &c).norm_max(), 0.0, "KCL for every mesh");
        t.check_basis(&c).unwrap();
    }

    #[test]
    fn cycle_bases_close_and_count() {
        // One coil closed on itself.
        check(&Topology::new(1, vec![(0, 0)]).unwrap());
        // Four branches between two nodes (the cross-connected figure-eights): three meshes.
        let t = Topology::new(2, vec![(0, 1), (1, 0), (0, 1), (1, 0)]).unwrap();
        assert_eq!(t.n_meshes(), 3);
        check(&t);
        // The same with the two cables as branches: 4 nodes, 6 branches, 3 meshes.
        let t = Topology::new(4, vec![(0, 1), (2, 3), (0, 2), (1, 0), (3, 2), (1, 3)]).unwrap();
        assert_eq!(t.n_meshes(), 3);
        check(&t);
        // Two components (a bridge-free wheel and a separate triangle), an isolated node, a
        // tree branch hanging off (no mesh through it), parallel branches.
        let t = Topology::new(
            9,
            vec![
                (0, 1),
                (1, 2),
                (2, 3),
                (3, 0),
                (4, 0),
                (4, 1),
                (4, 2),
                (4, 3),
                (5, 6),
                (6, 7),
                (7, 5),
                (7, 5),
                (2, 8),
            ],
        )
        .unwrap();
        // 13 branches, 9 nodes... node 8 hangs on branch 12; no isolated node here.
        assert_eq!(t.components(), 2);
        assert_eq!(t.n_meshes(), 13 - 9 + 2);
        check(&t);
        let c = t.fundamental_basis().unwrap();
        assert!(
            (0..c.ncols()).all(|m| c[(12, m)] == 0.0),
            "no mesh through a hanging branch"
        );
        let t = Topology::new(3, vec![(0, 1), (1, 0)]).unwrap();
        assert_eq!((t.components(), t.n_meshes()), (2, 1));
        check(&t);
    }

    #[test]
    fn bad_graphs_and_bases_are_named() {
        assert_eq!(
            Topology::new(2, vec![(0, 2)]),
            Err(TopologyError::MissingNode {
                branch: 0,
                node: 2,
                nodes: 2
            })
        );
        let tree = Topology::new(3, vec![(0, 1), (1, 2)]).unwrap();
        assert_eq!(tree.fundamental_basis(), Err(TopologyError::NoMesh));
        let t = Topology::new(2, vec![(0, 1), (1, 0), (0, 1)]).unwrap();
        let columns = |c: [[f64; 3]; 2]| Mat::from_fn(3, 2, |b, m| c[m][b]);
        let open = columns([[1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]);
        assert_eq!(
            t.check_basis(&open),
            Err(TopologyError::NotClosed { mesh: 0, node: 0 })
        );
        let twice = columns([[1.0, 1.0, 0.0], [2.0, 2.0, 0.0]]);
        assert_eq!(
            t.check_basis(&twice),
            Err(TopologyError::Dependent { rank: 1, meshes: 2 })
        );
    }
}
