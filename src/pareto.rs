//! Pareto selection: non-dominated sorting, crowding distance, hypervolume and the knee point
//! of a set of objective vectors.
//!
//! Every function here works on *minimisation* vectors (an objective to maximise is negated by
//! the caller) and knows nothing of tires, journals or optimisers: NSGA-II ranks its population
//! with it, and the study report selects and measures the front of every feasible evaluation
//! with it.

/// Whether `a` Pareto-dominates `b` (minimisation): no worse in every objective and better in
/// at least one.
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    let mut better = false;
    for (x, y) in a.iter().zip(b) {
        if x > y {
            return false;
        }
        better |= x < y;
    }
    better
}

/// Indices of the non-dominated points of `points`, in input order (duplicates all kept).
pub fn non_dominated(points: &[Vec<f64>]) -> Vec<usize> {
    (0..points.len())
        .filter(|&i| !points.iter().any(|q| dominates(q, &points[i])))
        .collect()
}

/// Fast non-dominated sorting (Deb et al. 2002) under a domination relation: the fronts in
/// order, each front's indices ascending. `dom(i, j)`: whether `i` dominates `j`.
pub fn sort_by(n: usize, dom: impl Fn(usize, usize) -> bool) -> Vec<Vec<usize>> {
    let mut dominated: Vec<Vec<usize>> = vec![vec![]; n];
    let mut count = vec![0usize; n];
    for i in 0..n {
        for j in 0..n {
            if i != j && dom(i, j) {
                dominated[i].push(j);
            } else if i != j && dom(j, i) {
                count[i] += 1;
            }
        }
    }
    let mut fronts = vec![];
    let mut current: Vec<usize> = (0..n).filter(|&i| count[i] == 0).collect();
    while !current.is_empty() {
        let mut next = vec![];
        for &i in &current {
            for &j in &dominated[i] {
                count[j] -= 1;
                if count[j] == 0 {
                    next.push(j);
                }
            }
        }
        next.sort_unstable();
        fronts.push(current);
        current = next;
    }
    fronts
}

/// Non-dominated sorting of objective vectors (plain Pareto domination).
pub fn non_dominated_sort(points: &[Vec<f64>]) -> Vec<Vec<usize>> {
    sort_by(points.len(), |i, j| dominates(&points[i], &points[j]))
}

/// Crowding distance of each member of `front` (indices into `points`), in the order of
/// `front`: the sum over objectives of the normalised gap between each point's neighbours;
/// the extremes of every objective get infinity (Deb et al. 2002).
pub fn crowding_distance(points: &[Vec<f64>], front: &[usize]) -> Vec<f64> {
    let n = front.len();
    let mut d = vec![0.0; n];
    if n == 0 {
        return d;
    }
    let m = points[front[0]].len();
    for k in 0..m {
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| points[front[a]][k].total_cmp(&points[front[b]][k]));
        let lo = points[front[order[0]]][k];
        let hi = points[front[order[n - 1]]][k];
        d[order[0]] = f64::INFINITY;
        d[order[n - 1]] = f64::INFINITY;
        if hi > lo {
            for w in 1..n.saturating_sub(1) {
                let gap = points[front[order[w + 1]]][k] - points[front[order[w - 1]]][k];
                d[order[w]] += gap / (hi - lo);
            }
        }
    }
    d
}

/// The hypervolume dominated by `points` and bounded by `reference` (minimisation): the
/// Lebesgue measure of {y : some p ≤ y ≤ reference}. Points not strictly better than the
/// reference in every objective add nothing. Exact: a sweep in 2-D, and for 3 and more
/// objectives slicing along the last objective (HSO, While et al. 2006), which is fast at the
/// front sizes of a study (tens of points).
pub fn hypervolume(points: &[Vec<f64>], reference: &[f64]) -> f64 {
    let pts: Vec<&[f64]> = points
        .iter()
        .map(|p| p.as_slice())
        .filter(|p| p.iter().zip(reference).all(|(a, r)| a < r))
        .collect();
    hso(pts, reference)
}

fn hso(mut pts: Vec<&[f64]>, r: &[f64]) -> f64 {
    let m = r.len();
    if pts.is_empty() {
        return 0.0;
    }
    match m {
        1 => r[0] - pts.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min),
        2 => {
            pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
            let mut hv = 0.0;
            let mut top = r[1];
            for p in pts {
                if p[1] < top {
                    hv += (r[0] - p[0]) * (top - p[1]);
                    top = p[1];
                }
            }
            hv
        }
        _ => {
            // Slices between consecutive values of the last objective: in each, the points at
            // or below the slice's bottom, projected onto the other objectives.
            pts.sort_by(|a, b| a[m - 1].total_cmp(&b[m - 1]));
            let mut hv = 0.0;
            for i in 0..pts.len() {
                let top = if i + 1 < pts.len() {
                    pts[i + 1][m - 1]
                } else {
                    r[m - 1]
                };
                let depth = top - pts[i][m - 1];
                if depth > 0.0 {
                    let slice: Vec<&[f64]> = pts[..=i].iter().map(|p| &p[..m - 1]).collect();
                    hv += depth * hso(slice, &r[..m - 1]);
                }
            }
            hv
        }
    }
}

/// One group's front among several (the runs of a design family, say): see [`group_fronts`].
#[derive(Debug, Clone, PartialEq)]
pub struct GroupFront {
    /// Indices into the points: the group's non-dominated set, one per objective vector,
    /// sorted by the first objective.
    pub front: Vec<usize>,
    /// The hypervolume of `front` against the common reference point.
    pub hypervolume: f64,
    /// For every group (this one included, where it is 0), how many members of that group's
    /// front some member of this front dominates.
    pub dominates: Vec<usize>,
}

/// The front of each group of `points` (`group[i]` < `n_groups`: the group of point `i`),
/// each one's hypervolume against `reference`, and how many of each other group's front it
/// dominates. Deterministic in the input order alone, so the same evaluations give the same
/// fronts however they were computed.
pub fn group_fronts(
    points: &[Vec<f64>],
    group: &[usize],
    n_groups: usize,
    reference: &[f64],
) -> Vec<GroupFront> {
    let fronts: Vec<Vec<usize>> = (0..n_groups)
        .map(|g| {
            let members: Vec<usize> = (0..points.len()).filter(|&i| group[i] == g).collect();
            let pts: Vec<Vec<f64>> = members.iter().map(|&i| points[i].clone()).collect();
            let mut front: Vec<usize> = vec![];
            for k in non_dominated(&pts) {
                if !front.iter().any(|&j| points[j] == pts[k]) {
                    front.push(members[k]);
                }
            }
            front.sort_by(|&a, &b| points[a][0].total_cmp(&points[b][0]));
            front
        })
        .collect();
    fronts
        .iter()
        .map(|front| GroupFront {
            front: front.clone(),
            hypervolume: hypervolume(
                &front.iter().map(|&i| points[i].clone()).collect::<Vec<_>>(),
                reference,
            ),
            dominates: fronts
                .iter()
                .map(|other| {
                    other
                        .iter()
                        .filter(|&&j| front.iter().any(|&i| dominates(&points[i], &points[j])))
                        .count()
                })
                .collect(),
        })
        .collect()
}

/// The rule [`knee`] applies, for reports.
pub const KNEE_RULE: &str = "in objective space normalised by the front's ideal and nadir \
    points, the design farthest below the hyperplane through the normalised extremes \
    (Σ f̂ = 1), i.e. the smallest sum of normalised objectives; with two objectives this is \
    the largest distance to the line between the two extreme designs";

/// The knee of a front (indices into `points`, all mutually non-dominated): see
/// [`KNEE_RULE`]. Ties go to the earlier member of `front`; `None` for an empty front.
pub fn knee(points: &[Vec<f64>], front: &[usize]) -> Option<usize> {
    let first = *front.first()?;
    let m = points[first].len();
    let lo: Vec<f64> = (0..m)
        .map(|k| {
            front
                .iter()
                .map(|&i| points[i][k])
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let hi: Vec<f64> = (0..m)
        .map(|k| {
            front
                .iter()
                .map(|&i| points[i][k])
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .collect();
    let score = |i: usize| -> f64 {
        (0..m)
            .map(|k| {
                if hi[k] > lo[k] {
                    (points[i][k] - lo[k]) / (hi[k] - lo[k])
                } else {
                    0.0
                }
            })
            .sum()
    };
    front
        .iter()
        .copied()
        .fold(None::<(usize, f64)>, |best, i| {
            let s = score(i);
            match best {
                Some((_, b)) if b <= s => best,
                _ => Some((i, s)),
            }
        })
        .map(|b| b.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(v: &[&[f64]]) -> Vec<Vec<f64>> {
        v.iter().map(|p| p.to_vec()).collect()
    }

    #[test]
    fn domination_and_sorting_by_hand() {
        assert!(dominates(&[1.0, 2.0], &[1.0, 3.0]));
        assert!(!dominates(&[1.0, 2.0], &[1.0, 2.0]));
        assert!(!dominates(&[1.0, 3.0], &[2.0, 2.0]));
        // Fronts: {a, b, c} (a trade-off), {d, e} (each dominated by one of the first), {f}.
        let p = pts(&[
            &[1.0, 5.0], // a
            &[2.0, 3.0], // b
            &[4.0, 1.0], // c
            &[3.0, 4.0], // d: dominated by b
            &[5.0, 2.0], // e: dominated by c
            &[6.0, 6.0], // f: dominated by d and e
        ]);
        assert_eq!(
            non_dominated_sort(&p),
            vec![vec![0, 1, 2], vec![3, 4], vec![5]]
        );
        assert_eq!(non_dominated(&p), vec![0, 1, 2]);
    }

    #[test]
    fn crowding_distance_by_hand() {
        // Four points on a line from (0, 3) to (3, 0): the ends are infinite, the inner ones
        // see a gap of 2 out of 3 in each objective: 2/3 + 2/3.
        let p = pts(&[&[0.0, 3.0], &[1.0, 2.0], &[2.0, 1.0], &[3.0, 0.0]]);
        let d = crowding_distance(&p, &[0, 1, 2, 3]);
        assert!(d[0].is_infinite() && d[3].is_infinite());
        for v in &d[1..3] {
            assert!((v - 4.0 / 3.0).abs() < 1e-12, "{v}");
        }
        // Uneven spacing: (0,4), (1,3), (3,1), (4,0): inner gaps 3/4 + 3/4 each.
        let p = pts(&[&[0.0, 4.0], &[1.0, 3.0], &[3.0, 1.0], &[4.0, 0.0]]);
        let d = crowding_distance(&p, &[2, 0, 3, 1]);
        assert!((d[0] - 1.5).abs() < 1e-12 && (d[3] - 1.5).abs() < 1e-12);
        assert!(d[1].is_infinite() && d[2].is_infinite());
    }

    #[test]
    fn hypervolume_2d_by_hand() {
        // Staircase (1,3), (2,2), (3,1) under (4,4): 3·1 + 2·1 + 1·1 = 6.
        let p = pts(&[&[1.0, 3.0], &[2.0, 2.0], &[3.0, 1.0]]);
        assert!((hypervolume(&p, &[4.0, 4.0]) - 6.0).abs() < 1e-12);
        // A dominated point and one outside the reference change nothing.
        let mut q = p.clone();
        q.push(vec![3.0, 3.0]);
        q.push(vec![0.5, 4.5]);
        assert!((hypervolume(&q, &[4.0, 4.0]) - 6.0).abs() < 1e-12);
        // One point: its box.
        assert!((hypervolume(&pts(&[&[1.0, 2.0]]), &[3.0, 5.0]) - 6.0).abs() < 1e-12);
        assert_eq!(hypervolume(&[], &[1.0, 1.0]), 0.0);
    }

    #[test]
    fn hypervolume_3d_by_hand() {
        // One point: its box 3·2·1.
        let r = [4.0, 4.0, 4.0];
        assert!((hypervolume(&pts(&[&[1.0, 2.0, 3.0]]), &r) - 6.0).abs() < 1e-12);
        // Two boxes [1,4]x[1,4]x[3,4] (9) and [2,4]x[2,4]x[1,4] (12), overlap
        // [2,4]x[2,4]x[3,4] (4): 9 + 12 - 4 = 17.
        let p = pts(&[&[1.0, 1.0, 3.0], &[2.0, 2.0, 1.0]]);
        assert!((hypervolume(&p, &r) - 17.0).abs() < 1e-12);
        // (0,1,1), (1,0,1), (1,1,0) under (2,2,2): each box is 2·1·1 = 2, every pair and the
        // triple overlap in the unit cube [1,2]³: 3·2 − 3·1 + 1 = 4 (inclusion–exclusion).
        let p = pts(&[&[0.0, 1.0, 1.0], &[1.0, 0.0, 1.0], &[1.0, 1.0, 0.0]]);
        assert!((hypervolume(&p, &[2.0, 2.0, 2.0]) - 4.0).abs() < 1e-12);
        // A front flat in the third objective: the 2-D staircase (6) times the depth (2).
        let p = pts(&[&[1.0, 3.0, 0.0], &[2.0, 2.0, 0.0], &[3.0, 1.0, 0.0]]);
        assert!((hypervolume(&p, &[4.0, 4.0, 2.0]) - 12.0).abs() < 1e-12);
    }

    #[test]
    fn group_fronts_by_hand() {
        // Group 0: a staircase (1,3), (3,1) and a point it dominates (3,3), and a duplicate of
        // (1,3). Group 1: (2,2) (non-dominated against group 0) and (1.5,3.5), which (1,3)
        // dominates. Group 2: (0.5, 0.5), which dominates everything else, and is alone.
        let p = pts(&[
            &[1.0, 3.0],
            &[3.0, 3.0],
            &[2.0, 2.0],
            &[3.0, 1.0],
            &[1.5, 3.5],
            &[1.0, 3.0],
            &[0.5, 0.5],
        ]);
        let g = [0, 0, 1, 0, 1, 0, 2];
        let r = [5.0, 5.0];
        let f = group_fronts(&p, &g, 3, &r);
        assert_eq!(f[0].front, vec![0, 3]);
        // Group 1's front is (1.5,3.5) and (2,2): (1.5,3.5) is dominated only across groups.
        assert_eq!(f[1].front, vec![4, 2]);
        assert_eq!(f[2].front, vec![6]);
        // Hypervolumes under (5,5): {(1,3),(3,1)}: 4·2 + 2·2 = 12; {(1.5,3.5),(2,2)}:
        // 3.5·1.5 + 3·1.5 = 9.75; (0.5,0.5): 4.5² = 20.25.
        assert!((f[0].hypervolume - 12.0).abs() < 1e-12);
        assert!((f[1].hypervolume - 9.75).abs() < 1e-12);
        assert!((f[2].hypervolume - 20.25).abs() < 1e-12);
        // (1,3) dominates (1.5,3.5); nothing of group 1 dominates group 0's front; group 2
        // dominates both fronts whole; nothing dominates a front of its own group.
        assert_eq!(f[0].dominates, vec![0, 1, 0]);
        assert_eq!(f[1].dominates, vec![0, 0, 0]);
        assert_eq!(f[2].dominates, vec![2, 2, 0]);
        // An empty group has an empty front and volume.
        let f = group_fronts(&p, &g, 4, &r);
        assert!(f[3].front.is_empty() && f[3].hypervolume == 0.0);
        assert_eq!(f[3].dominates, vec![0, 0, 0, 0]);
    }

    #[test]
    fn the_knee_of_a_convex_front_is_its_bulge() {
        // (0,1), (0.2,0.3), (0.5,0.15), (1,0): normalised sums 1, 0.5, 0.65, 1.
        let p = pts(&[&[0.0, 1.0], &[0.2, 0.3], &[0.5, 0.15], &[1.0, 0.0]]);
        assert_eq!(knee(&p, &[0, 1, 2, 3]), Some(1));
        // Scaling an objective does not move it (normalised space).
        let s: Vec<Vec<f64>> = p.iter().map(|v| vec![v[0] * 100.0, v[1]]).collect();
        assert_eq!(knee(&s, &[0, 1, 2, 3]), Some(1));
        assert_eq!(knee(&p, &[]), None);
    }
}
