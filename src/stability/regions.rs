//! Where the particles of a configuration sit, so that a mode can be said to sit on the outer
//! boundary, in the interior or at the edge of a void.
//!
//! A particle is on a surface when it has fewer than 90 % of the largest neighbour count (a
//! kernel support cut by free space loses at least a tenth of its neighbours on a lattice).
//! Surface particles joined through neighbour links form surface patches. A patch is the
//! outer boundary of its body (a connected component of the neighbour graph) when it holds a
//! particle at one of the body's extreme coordinates (its lowest or highest x, y or z);
//! every other patch lines a void (a hole, such as a ring's inner edge), since a void lies
//! inside its body's extent. A void closer to the outer edge than the surface layers' depth
//! (about a kernel support each) joins the outer patch and counts as boundary. A periodic
//! block has no surface, and a void in it is found as any other.

use serde::Serialize;

use crate::lattice::Vec3;
use crate::scheme::forces::Link;

/// Where a particle sits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Region {
    /// Full neighbourhood.
    Interior,
    /// On the outer surface of its body.
    Boundary,
    /// On the edge of a void inside its body.
    Void,
}

impl Region {
    /// Every region, in the order of [`Region::index`].
    pub const ALL: [Region; 3] = [Region::Interior, Region::Boundary, Region::Void];

    /// Position in [`Region::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The region's name as the reports print it.
    pub fn name(self) -> &'static str {
        match self {
            Region::Interior => "interior",
            Region::Boundary => "boundary",
            Region::Void => "void",
        }
    }
}

/// The region of every particle at `x` with neighbour links `links` (symmetric).
pub fn regions(x: &[Vec3], links: &[Vec<Link>]) -> Vec<Region> {
    let n = x.len();
    let most = links.iter().map(Vec::len).max().unwrap_or(0);
    let surface: Vec<bool> = links
        .iter()
        .map(|l| (l.len() as f64) < 0.9 * most as f64)
        .collect();
    let body = components(links, &|_| true);
    let patch = components(links, &|i| surface[i]);
    // The particles at each body's extreme coordinates: (lowest, highest) per axis.
    let bodies = body.iter().flatten().map(|&b| b + 1).max().unwrap_or(0);
    let mut extreme: Vec<[(usize, usize); 3]> = vec![[(usize::MAX, usize::MAX); 3]; bodies];
    for i in 0..n {
        let Some(b) = body[i] else { continue };
        for (axis, (lo, hi)) in extreme[b].iter_mut().enumerate() {
            if *lo == usize::MAX || x[i][axis] < x[*lo][axis] {
                *lo = i;
            }
            if *hi == usize::MAX || x[i][axis] > x[*hi][axis] {
                *hi = i;
            }
        }
    }
    let patches = patch.iter().flatten().map(|&p| p + 1).max().unwrap_or(0);
    let mut outer = vec![false; patches];
    for axes in &extreme {
        // Only the axes along which the body extends: in 2D every z is equal, and taking the
        // particle that happens to come first as "extreme" in z would make its patch, even a
        // void's, the boundary. A body with no extent at all (one particle) is all boundary.
        let spread: Vec<&(usize, usize)> = axes
            .iter()
            .enumerate()
            .filter(|(a, (lo, hi))| x[*lo][*a] < x[*hi][*a])
            .map(|(_, e)| e)
            .collect();
        let ends = if spread.is_empty() {
            vec![&axes[0]]
        } else {
            spread
        };
        for &i in ends.into_iter().flat_map(|(lo, hi)| [lo, hi]) {
            if let Some(p) = patch[i] {
                outer[p] = true;
            }
        }
    }
    patch
        .iter()
        .map(|p| match p {
            None => Region::Interior,
            Some(p) if outer[*p] => Region::Boundary,
            Some(_) => Region::Void,
        })
        .collect()
}

/// The connected components of the particles `i` with `member(i)` under the links among
/// them: a component number per member, `None` for the others.
fn components(links: &[Vec<Link>], member: &dyn Fn(usize) -> bool) -> Vec<Option<usize>> {
    let mut label: Vec<Option<usize>> = vec![None; links.len()];
    let mut count = 0;
    let mut stack = Vec::new();
    for start in 0..links.len() {
        if label[start].is_some() || !member(start) {
            continue;
        }
        label[start] = Some(count);
        stack.push(start);
        while let Some(i) = stack.pop() {
            for l in &links[i] {
                let j = l.j as usize;
                if label[j].is_none() && member(j) {
                    label[j] = Some(count);
                    stack.push(j);
                }
            }
        }
        count += 1;
    }
    label
}
