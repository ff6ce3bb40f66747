//! The grid's pair sets equal brute-force O(N^2) pair sets exactly, and the
//! own lists equal one search per particle in order and in every bit of r_ij^2.

use feather::domain::Domain;
use feather::neighbour_tree::NeighbourTree;
use feather::neighbours::{NeighbourGrid, NeighbourLists};
use nalgebra::Vector2;
use proptest::prelude::*;
use std::collections::BTreeSet;

const SUPPORT: f64 = 2.0;

fn check(domain: Domain, mut position: Vec<Vector2<f64>>, mut h: Vec<f64>) {
    let mut grid = NeighbourGrid::default();
    let order = grid.build(&position, &h, SUPPORT, &domain).to_vec();
    position = order.iter().map(|&k| position[k as usize]).collect();
    h = order.iter().map(|&k| h[k as usize]).collect();
    let mut lists = NeighbourLists::default();
    lists.build(&grid, &position, &h, SUPPORT);
    let n = position.len();
    for i in 0..n {
        let mut own = BTreeSet::new();
        let mut all = BTreeSet::new();
        for j in 0..n {
            let r2 = domain.separation(&position[i], &position[j]).norm_squared();
            let (ri, rj) = (SUPPORT * h[i], SUPPORT * h[j]);
            if r2 < ri * ri {
                own.insert(j);
            }
            if r2 < ri * ri || r2 < rj * rj {
                all.insert(j);
            }
        }
        let got_own: BTreeSet<usize> = lists.own(i).iter().map(|&j| j as usize).collect();
        assert_eq!(got_own.len(), lists.own(i).len(), "duplicate in own list of {i}");
        assert_eq!(got_own, own, "own list of particle {i}");
        let got_all: Vec<usize> = lists.all(i).collect();
        let got_all_set: BTreeSet<usize> = got_all.iter().copied().collect();
        assert_eq!(got_all_set.len(), got_all.len(), "duplicate in list of {i}");
        assert_eq!(got_all_set, all, "symmetric list of particle {i}");
        let (mut alone, mut alone_r2) = (Vec::new(), Vec::new());
        grid.collect_within(&position[i], SUPPORT * h[i], &position, &mut alone, &mut alone_r2);
        let (listed, listed_r2) = lists.own_with_r2(i);
        assert_eq!(listed, &alone[..], "own list of {i} against its own search");
        let bits = |r2: &[f64]| r2.iter().map(|r| r.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(listed_r2), bits(&alone_r2), "r^2 of the own list of {i}");
    }
}

fn particles(
    n: std::ops::Range<usize>,
    lo: f64,
    hi: f64,
    hmin: f64,
    hmax: f64,
) -> impl Strategy<Value = (Vec<Vector2<f64>>, Vec<f64>)> {
    n.prop_flat_map(move |n| {
        (
            prop::collection::vec((lo..hi, lo..hi).prop_map(|(x, y)| Vector2::new(x, y)), n),
            prop::collection::vec(hmin..hmax, n),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn periodic_box_matches_brute_force((pos, h) in particles(1..400, 0.0, 1.0, 0.005, 0.12)) {
        check(Domain::periodic_box([0.0, 0.0], [1.0, 1.0]), pos, h);
    }

    #[test]
    fn open_domain_matches_brute_force((pos, h) in particles(1..400, -3.0, 3.0, 0.005, 0.6)) {
        check(Domain::open_box([-10.0, -10.0], [10.0, 10.0]), pos, h);
    }

    /// A few far-flung particles make the grid fall back to its trimmed box and
    /// clamp outliers into the edge cells.
    #[test]
    fn open_domain_with_outliers_matches_brute_force(
        (mut pos, mut h) in particles(100..300, -1.0, 1.0, 0.005, 0.1),
        far in prop::collection::vec((-1e4..1e4f64, -1e4..1e4f64, 0.01..50.0f64), 1..6),
    ) {
        for (x, y, hf) in far {
            pos.push(Vector2::new(x, y));
            h.push(hf);
        }
        check(Domain::open_box([-1e5, -1e5], [1e5, 1e5]), pos, h);
    }

    /// A slab: periodic in y only.
    #[test]
    fn slab_matches_brute_force((pos, h) in particles(1..300, 0.0, 1.0, 0.005, 0.1)) {
        let domain = Domain { min: [0.0, 0.0], max: [1.0, 1.0], periodic: [false, true] };
        check(domain, pos, h);
    }

    /// Nearly equal h: the particles of a cell share one search.
    #[test]
    fn shared_cell_searches_match_brute_force(
        (pos, h) in particles(1..1500, 0.0, 1.0, 0.02, 0.024),
        periodic in (any::<bool>(), any::<bool>()),
    ) {
        let domain = Domain { min: [0.0, 0.0], max: [1.0, 1.0], periodic: [periodic.0, periodic.1] };
        check(domain, pos, h);
    }
}

/// Listing again only the particles whose h changed gives exactly the lists of
/// a full build with the new h: the same own and extra lists in the same order.
/// Over 1000 particles, so the changed ones fall into several chunks.
#[test]
fn relisting_changed_particles_equals_a_full_build() {
    let domain = Domain::periodic_box([0.0, 0.0], [1.0, 1.0]);
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig::with_cases(16));
    let strategy =
        (particles(1000..1400, 0.0, 1.0, 0.005, 0.05), prop::collection::vec((0..1000usize, 0.2..3.0f64), 1..40));
    runner
        .run(&strategy, |((position, mut h), changes)| {
            let mut grid = NeighbourGrid::default();
            let order = grid.build(&position, &h, SUPPORT, &domain).to_vec();
            let position: Vec<_> = order.iter().map(|&k| position[k as usize]).collect();
            h = order.iter().map(|&k| h[k as usize]).collect();
            let mut relisted = NeighbourLists::default();
            relisted.build(&grid, &position, &h, SUPPORT);
            let mut changed: Vec<usize> = changes.iter().map(|&(i, _)| i).collect();
            for &(i, factor) in &changes {
                h[i] *= factor;
            }
            changed.sort_unstable();
            changed.dedup();
            relisted.relist_own(&changed, &grid, &position, &h, SUPPORT);
            relisted.build_extra(&h, SUPPORT);
            let mut full = NeighbourLists::default();
            full.build(&grid, &position, &h, SUPPORT);
            for i in 0..position.len() {
                prop_assert_eq!(relisted.own(i), full.own(i), "own list of {}", i);
                prop_assert_eq!(relisted.extra(i), full.extra(i), "extra list of {}", i);
            }
            Ok(())
        })
        .unwrap();
}

/// Listing only the active particles through the tree gives
/// each of them the own set and the extra list of a full build, and every other
/// particle empty lists: smoothing lengths spread over a factor 36, in a
/// periodic box and in an open one.
#[test]
fn active_lists_through_the_tree_equal_a_full_build() {
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig::with_cases(24));
    let strategy = (
        particles(600..1200, 0.0, 1.0, 0.005, 0.006),
        prop::collection::vec(1.0..30.0f64, 1200),
        prop::collection::vec(0..1200usize, 1..200),
        any::<bool>(),
    );
    runner
        .run(&strategy, |((position, h), spread, active, periodic)| {
            let domain = if periodic {
                Domain::periodic_box([0.0, 0.0], [1.0, 1.0])
            } else {
                Domain::open_box([0.0, 0.0], [1.0, 1.0])
            };
            let h: Vec<f64> = h.iter().zip(&spread).map(|(h, s)| h * s).collect();
            let mut grid = NeighbourGrid::default();
            let order = grid.build(&position, &h, SUPPORT, &domain).to_vec();
            let position: Vec<_> = order.iter().map(|&k| position[k as usize]).collect();
            let h: Vec<_> = order.iter().map(|&k| h[k as usize]).collect();
            let mut full = NeighbourLists::default();
            full.build(&grid, &position, &h, SUPPORT);
            let mut active: Vec<usize> = active.into_iter().filter(|&i| i < position.len()).collect();
            active.sort_unstable();
            active.dedup();
            let mut tree = NeighbourTree::default();
            tree.build(&position, &h, SUPPORT, &domain);
            let mut partial = NeighbourLists::default();
            partial.build_active(&active, &tree, &position, &h, SUPPORT);
            for i in 0..position.len() {
                if active.binary_search(&i).is_ok() {
                    let own = |lists: &NeighbourLists| lists.own(i).iter().copied().collect::<BTreeSet<u32>>();
                    prop_assert_eq!(own(&partial), own(&full), "own list of {}", i);
                    prop_assert_eq!(partial.own(i).len(), full.own(i).len(), "own list of {}", i);
                    prop_assert_eq!(partial.extra(i), full.extra(i), "extra list of {}", i);
                } else {
                    prop_assert!(partial.own(i).is_empty() && partial.extra(i).is_empty(), "lists of inactive {}", i);
                }
            }
            Ok(())
        })
        .unwrap();
}

/// A particle one ulp below the top of a periodic axis, where (x - min) / width
/// rounds up to the number of cells, must stay in the top cell (it once wrapped
/// into cell 0 and dropped out of its neighbours' lists). Grids of 16 to 28 cells
/// across a [-0.5, 0.5) box, where that rounding happens for several widths.
#[test]
fn particle_one_ulp_below_the_periodic_edge_keeps_its_neighbours() {
    let top = 0.5f64.next_down();
    for cells in 16..=28 {
        let h = 1.0 / (SUPPORT * cells as f64) * 1.001;
        let mut position = vec![Vector2::new(top, 0.0), Vector2::new(top, top)];
        for k in 0..40 {
            let x = -0.5 + (k as f64 + 0.5) / 40.0;
            position.push(Vector2::new(x, 0.5 * x));
            position.push(Vector2::new(top - 0.3 * h * (k % 7) as f64, x));
        }
        let n = position.len();
        check(Domain::periodic_box([-0.5, -0.5], [0.5, 0.5]), position, vec![h; n]);
    }
}
