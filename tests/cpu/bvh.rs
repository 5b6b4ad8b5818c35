//! The host-built BVH: every triangle exactly once, boxes that hold their contents, bounded
//! depth, and a traversal that finds the same closest hit as testing every triangle.

use glam::Vec3;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg32;
use strata::bvh::{Bvh, MAX_DEPTH};
use strata::cpu::bvh::{trace_closest, trace_occluded};
use strata::cpu::intersect::{NO_HIT, intersect_triangle, prepare_watertight_ray};
use strata::device_data::scene_data::{DeviceScene, RenderChoices, SceneData};
use strata::scene::{Camera, Material, Scene, Triangle};

fn random_triangles(rng: &mut Pcg32, n: usize) -> Vec<[Vec3; 3]> {
    (0..n)
        .map(|_| {
            let c = Vec3::new(rng.random(), rng.random(), rng.random()) * 10.0;
            let mut corner = || c + Vec3::new(rng.random(), rng.random(), rng.random()) - Vec3::splat(0.5);
            [corner(), corner(), corner()]
        })
        .collect()
}

fn check_structure(bvh: &Bvh, triangles: &[[Vec3; 3]]) {
    let mut seen = vec![false; triangles.len()];
    for &t in &bvh.triangle_order {
        assert!(!seen[t as usize], "triangle {t} appears twice");
        seen[t as usize] = true;
    }
    assert!(seen.iter().all(|&s| s), "a triangle is missing");
    assert!(bvh.depth <= MAX_DEPTH);
    // Walk the tree: children inside parents, leaf triangles inside leaves, every slot covered once.
    let mut covered = vec![0u32; triangles.len()];
    let mut stack = vec![(0usize, 1usize)];
    while let Some((i, depth)) = stack.pop() {
        assert!(depth <= MAX_DEPTH);
        let node = bvh.nodes[i];
        let (lo, hi) = (Vec3::from(node.bounds_min), Vec3::from(node.bounds_max));
        let inside = |p: Vec3| p.cmpge(lo).all() && p.cmple(hi).all();
        if node.count > 0 {
            for slot in node.left_first..node.left_first + node.count {
                covered[slot as usize] += 1;
                let t = &triangles[bvh.triangle_order[slot as usize] as usize];
                assert!(t.iter().all(|&p| inside(p)), "triangle outside its leaf");
            }
        } else {
            for child in [i + 1, node.left_first as usize] {
                let c = bvh.nodes[child];
                assert!(inside(Vec3::from(c.bounds_min)) && inside(Vec3::from(c.bounds_max)), "child outside parent");
                stack.push((child, depth + 1));
            }
        }
    }
    assert!(covered.iter().all(|&c| c == 1), "every triangle slot is in exactly one leaf");
}

#[test]
fn build_holds_every_triangle_once_inside_its_boxes() {
    let mut rng = Pcg32::seed_from_u64(1);
    for n in [1, 2, 3, 7, 100, 5000] {
        let triangles = random_triangles(&mut rng, n);
        check_structure(&Bvh::build(&triangles), &triangles);
    }
}

#[test]
fn every_builder_setting_and_the_reference_builder_make_valid_trees() {
    // The SAH builder at the bench's other settings, and obvhs's trees as Strata lays them out:
    // every triangle once inside its boxes, and the traversal's hits those of brute force.
    use strata::bvh::SahParams;
    let mut rng = Pcg32::seed_from_u64(5);
    let params = [
        SahParams { traversal_cost: 2.0, ..SahParams::DEFAULT },
        SahParams { traversal_cost: 4.0, max_leaf_size: 16, ..SahParams::DEFAULT },
        SahParams { max_leaf_size: 1, bins: 2, ..SahParams::DEFAULT },
        SahParams { bins: strata::bvh::MAX_BINS, ..SahParams::DEFAULT },
        SahParams { reinsertion_passes: 0, ..SahParams::DEFAULT },
        SahParams { reinsertion_passes: 3, ..SahParams::DEFAULT },
    ];
    for n in [1, 2, 3, 100, 2000] {
        let triangles = random_triangles(&mut rng, n);
        let boxes: Vec<(Vec3, Vec3)> = triangles.iter().map(|t| (t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2]))).collect();
        for p in params {
            check_structure(&Bvh::build_with(&boxes, p), &triangles);
        }
        let reference = strata::bvh::obvhs::build(&boxes, obvhs::BvhBuildParams::medium_build()).expect("within the stack's depth");
        check_structure(&reference, &triangles);
    }
    let triangles = random_triangles(&mut rng, 2000);
    let build = |boxes: &[(Vec3, Vec3)]| strata::bvh::obvhs::build(boxes, obvhs::BvhBuildParams::medium_build()).unwrap();
    let data = SceneData::with_choices(DeviceScene::with_bvh_builder(&scene_of(&triangles), 16, 16, &build), RenderChoices::default());
    let hits = check_against_brute_force(&data, &mut rng, false);
    assert!(hits > 5000, "the test rays should hit often ({hits})");
}

#[test]
fn reinsertion_lowers_the_sah_cost_and_keeps_every_hit() {
    // Each reinsertion puts a subtree where the interior area grows least, its old place among
    // the candidates: the cost never rises. Random triangles of mixed sizes (binning by centroid
    // handles the large ones poorly) leave it room to fall.
    use strata::bvh::{SahParams, sah_cost};
    let mut rng = Pcg32::seed_from_u64(6);
    let optimized = SahParams { reinsertion_passes: 3, ..SahParams::DEFAULT };
    for n in [3, 100, 5000] {
        let mut triangles = random_triangles(&mut rng, n);
        for t in triangles.iter_mut().step_by(7) {
            let c = (t[0] + t[1] + t[2]) / 3.0;
            *t = t.map(|p| c + (p - c) * 8.0);
        }
        let boxes: Vec<(Vec3, Vec3)> = triangles.iter().map(|t| (t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2]))).collect();
        let before = sah_cost(&Bvh::build_with(&boxes, SahParams { reinsertion_passes: 0, ..SahParams::DEFAULT }).nodes, 0, 2.0);
        let tree = Bvh::build_with(&boxes, optimized);
        check_structure(&tree, &triangles);
        let after = sah_cost(&tree.nodes, 0, 2.0);
        println!("{n} triangles: SAH cost {before:.3} -> {after:.3}");
        assert!(after <= before * (1.0 + 1e-5), "{n} triangles: SAH cost {before} rose to {after}");
        if n == 5000 {
            assert!(after < 0.97 * before, "{n} triangles: SAH cost {before} only fell to {after}");
        }
    }
    let triangles = random_triangles(&mut rng, 2000);
    let data = SceneData::with_choices(DeviceScene::with_bvh_builder(&scene_of(&triangles), 16, 16, &|boxes| Bvh::build_with(boxes, optimized)), RenderChoices::default());
    let hits = check_against_brute_force(&data, &mut rng, false);
    assert!(hits > 5000, "the test rays should hit often ({hits})");
}

#[test]
fn the_sah_cost_of_a_tree_is_its_nodes_areas_weighted_as_the_heuristic_says() {
    // Two unit cubes' worth of triangles at opposite corners of a 3-unit box: a root (half area
    // 27) over two leaves of half area 3 each, two and one triangles.
    use strata::bvh::BvhNode;
    let node = |lo: f32, hi: f32, left_first: u32, count: u32| BvhNode { bounds_min: [lo; 3], left_first, bounds_max: [hi; 3], count };
    let nodes = [node(0.0, 3.0, 2, 0), node(0.0, 1.0, 0, 2), node(2.0, 3.0, 2, 1)];
    let expected = 2.0 + (3.0 * 2.0 + 3.0 * 1.0) / 27.0;
    assert!((strata::bvh::sah_cost(&nodes, 0, 2.0) - expected).abs() < 1e-12);
    // A lone leaf costs its triangle count; an empty tree nothing.
    assert_eq!(strata::bvh::sah_cost(&nodes[1..2], 0, 2.0), 2.0);
    assert_eq!(strata::bvh::sah_cost(&[BvhNode::default()], 0, 2.0), 0.0);
}

#[test]
fn identical_triangles_do_not_recurse_forever() {
    // Centroids all equal: no SAH split exists; the builder must still terminate within MAX_DEPTH.
    let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let triangles = vec![t; 1000];
    let bvh = Bvh::build(&triangles);
    check_structure(&bvh, &triangles);
}

#[test]
fn trees_that_sah_would_make_too_deep_end_in_small_leaves_within_the_depth_bound() {
    // Triangles growing by sqrt(2) in size and distance along x: SAH peels them off a few at a
    // time, and with two bins two at a time, far deeper than MAX_DEPTH. Near the bound the builder splits
    // at the median instead, and every leaf stays within MAX_LEAF_SIZE (a wide child reference
    // has room for no more).
    let triangles: Vec<[Vec3; 3]> = (0..250)
        .map(|i| {
            let x = 2f32.powf(i as f32 / 2.0);
            [Vec3::new(x, 0.0, 0.0), Vec3::new(1.1 * x, 0.1 * x, 0.0), Vec3::new(x, 0.0, 0.1 * x)]
        })
        .collect();
    let boxes: Vec<(Vec3, Vec3)> = triangles.iter().map(|t| (t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2]))).collect();
    // Two bins: one candidate split per axis, at the middle, with two triangles above it;
    // without reinsertion, which would lift some of it, the median splits end exactly at the bound.
    use strata::bvh::{MAX_LEAF_SIZE, SahParams};
    let params = SahParams { bins: 2, max_leaf_size: MAX_LEAF_SIZE, reinsertion_passes: 0, ..SahParams::DEFAULT };
    let bvh = Bvh::build_with(&boxes, params);
    check_structure(&bvh, &triangles);
    assert_eq!(bvh.depth, MAX_DEPTH, "SAH alone should have gone deep");
    let largest = bvh.nodes.iter().map(|n| n.count as usize).max().unwrap();
    assert!(largest <= MAX_LEAF_SIZE, "a leaf of {largest} triangles");
    let data = SceneData::new(&scene_of(&triangles), 16, 16);
    check_wide_structure(&data);
}

#[test]
fn wide_trees_hold_every_triangle_once_inside_their_boxes_within_the_stack_bound() {
    // The collapse keeps each binary node's box for its child slot: children inside their
    // parents, triangles inside their leaves, every slot once, and few nodes narrow.
    let mut rng = Pcg32::seed_from_u64(7);
    for n in [1, 2, 3, 7, 100, 5000] {
        let triangles = random_triangles(&mut rng, n);
        let data = SceneData::new(&scene_of(&triangles), 16, 16);
        let widths = check_wide_structure(&data);
        let mean = widths.iter().sum::<usize>() as f64 / widths.len() as f64;
        let interior = Bvh::build(&triangles).nodes.iter().filter(|n| n.count == 0).count();
        println!("{n} triangles: {} wide nodes, {mean:.2} children each, {interior} binary interior nodes", widths.len());
        // Each node of three or four children stands for two or three binary ones.
        assert!(widths.len() as f64 <= 0.55 * interior as f64 + 1.0, "{n} triangles: {} wide nodes for {interior} binary", widths.len());
    }
}

#[test]
fn the_collapse_narrows_nodes_where_wide_ones_would_overflow_the_stack() {
    // A spine of 62 binary levels, each with a pair of single-triangle leaves beside the rest,
    // larger than the rest of the spine (`common::bvh`): greedy wide nodes (pairs' leaves and the
    // spine's remainder) would push more entries per binary level than the binary traversal's
    // two (four-wide ones: three per two levels, 66 in all on the way to the bottom). The
    // collapse must keep within MAX_DEPTH entries, and the traversal find every hit.
    use crate::common::bvh::{deepest_stack, nested_pairs, spine_tree};
    use strata::bvh::wide;
    let mut rng = Pcg32::seed_from_u64(8);
    let triangles = nested_pairs(62, 0);
    let data = SceneData::with_choices(DeviceScene::with_bvh_builder(&scene_of(&triangles), 16, 16, &spine_tree), RenderChoices::default());
    let widths = check_wide_structure(&data);
    assert_eq!(deepest_stack(&data), MAX_DEPTH, "the bound should be reached");
    // At the root, four children leave the 61 levels below within the bound.
    assert!(widths.contains(&4), "the collapse should still take four children where it can: {widths:?}");
    assert!(widths.contains(&2), "and two where four would overflow: {widths:?}");
    assert_eq!(wide::leaf_range(wide::leaf(5, 16)), (5, 16));
    let hits = check_against_brute_force(&data, &mut rng, false);
    assert!(hits > 100, "the test rays should hit ({hits})");
}

/// Every wide tree of `data`: child boxes inside their parent's slot, still triangles inside their
/// leaf's box, every triangle slot in exactly one leaf, and the stack within MAX_DEPTH entries.
/// Returns the number of children of every node.
fn check_wide_structure(data: &SceneData) -> Vec<usize> {
    use strata::bvh::wide::{EMPTY_CHILD, LEAF, WIDTH, leaf_range};
    use strata::cpu::motion::is_moving;
    let deepest = crate::common::bvh::deepest_stack(data);
    assert!(deepest <= MAX_DEPTH, "{deepest} stack entries");
    let mut covered = vec![0u32; data.params.triangle_count as usize];
    let mut widths = Vec::new();
    for &root in data.params.tree_roots.iter().filter(|&&r| r != strata::bvh::NO_NODE) {
        // (node, its box from the parent's slot)
        let mut stack = vec![(root, None::<(Vec3, Vec3)>)];
        while let Some((i, outer)) = stack.pop() {
            let node = data.scene.nodes[i as usize];
            let children: Vec<usize> = (0..WIDTH).filter(|&k| node.child(k) != EMPTY_CHILD).collect();
            assert!(!children.is_empty() && children.iter().enumerate().all(|(a, &k)| a == k), "children first: {node:?}");
            widths.push(children.len());
            for k in children {
                let (lo, hi) = node.child_box(k);
                let (lo, hi) = (Vec3::from(lo), Vec3::from(hi));
                if let Some((outer_lo, outer_hi)) = outer {
                    assert!(lo.cmpge(outer_lo).all() && hi.cmple(outer_hi).all(), "child outside its parent");
                }
                let child = node.child(k);
                if child & LEAF != 0 {
                    let (first, count) = leaf_range(child);
                    for slot in first..first + count {
                        covered[slot as usize] += 1;
                        if !is_moving(data, slot) {
                            let corners = &data.scene.triangle_vertices[3 * slot as usize..3 * slot as usize + 3];
                            assert!(corners.iter().all(|p| Vec3::from_slice(&p[..3]).cmpge(lo).all() && Vec3::from_slice(&p[..3]).cmple(hi).all()), "triangle outside its leaf");
                        }
                    }
                } else {
                    stack.push((child, Some((lo, hi))));
                }
            }
        }
    }
    assert!(covered.iter().all(|&c| c == 1), "every triangle slot is in exactly one leaf");
    widths
}

/// The triangle slots in the leaves of the wide tree from `root`.
fn wide_tree_slots(data: &SceneData, root: u32) -> Vec<u32> {
    use strata::bvh::wide::{LEAF, leaf_range};
    let (mut stack, mut slots) = (vec![root], Vec::new());
    while let Some(i) = stack.pop() {
        for child in data.scene.nodes[i as usize].used_children() {
            if child & LEAF != 0 {
                let (first, count) = leaf_range(child);
                slots.extend(first..first + count);
            } else {
                stack.push(child);
            }
        }
    }
    slots
}

fn scene_of(triangles: &[[Vec3; 3]]) -> Scene {
    Scene {
        environment_map: None,
        name: "random".into(),
        triangles: triangles
            .iter()
            .map(|&positions| Triangle { positions, normals: [Vec3::Z; 3], uvs: Default::default(), material: 0, motion: Vec::new(), tangents: None, colors: None, second_uvs: None })
            .collect(),
        materials: vec![Material::default()],
        textures: vec![],
        lights: vec![],
        camera: Camera::framing(Vec3::ZERO, Vec3::ONE),
        environment: Vec3::ONE,
    }
}

/// Random rays (at random instants where `random_time`) through the scene: the traversal finds
/// the closest hit, and the occlusion, that testing every triangle in BVH order with the same
/// watertight and alpha tests finds. Returns how many rays hit.
fn check_against_brute_force(data: &SceneData, rng: &mut Pcg32, random_time: bool) -> u32 {
    use strata::cpu::alpha::stops_at;
    use strata::cpu::intersect::safe_inverse;
    use strata::cpu::motion::triangle_positions;
    let mut hits = 0;
    for _ in 0..20_000 {
        let origin = Vec3::new(rng.random(), rng.random(), rng.random()) * 14.0 - Vec3::splat(2.0);
        let direction = (Vec3::new(rng.random(), rng.random(), rng.random()) * 2.0 - Vec3::ONE).normalize();
        let time: f32 = if random_time { rng.random() } else { 0.0 };
        let closest = trace_closest(data, origin, direction, time);
        let ray = prepare_watertight_ray(origin, direction);
        let mut best = (f32::MAX, NO_HIT);
        for i in 0..data.params.triangle_count {
            let [p0, p1, p2] = triangle_positions(data, i, time);
            let h = intersect_triangle(&ray, p0, p1, p2, best.0);
            if h.hit && stops_at(data, i, h.b1, h.b2, origin, safe_inverse(direction)) {
                best = (h.t, i);
            }
        }
        assert_eq!((closest.t, closest.triangle), best, "ray from {origin} along {direction} at {time}");
        assert_eq!(trace_occluded(data, origin, direction, f32::MAX, time), best.1 != NO_HIT);
        hits += (best.1 != NO_HIT) as u32;
    }
    hits
}

#[test]
fn traversal_finds_the_same_closest_hit_as_brute_force() {
    let mut rng = Pcg32::seed_from_u64(2);
    let triangles = random_triangles(&mut rng, 2000);
    let data = SceneData::new(&scene_of(&triangles), 16, 16);
    check_wide_structure(&data);
    let hits = check_against_brute_force(&data, &mut rng, false);
    assert!(hits > 5000, "the test rays should hit often ({hits})");
}

#[test]
fn traversal_finds_moving_triangles_wherever_they_are_in_the_shutter() {
    // Half the triangles move, then all of them: three keys each, every corner on a path of its
    // own (up to 3 units per segment), so their boxes must hold the whole sweep, in a tree of
    // their own after the still triangles' (from the root when nothing stays put). At random
    // instants, the traversal must find what testing every triangle at that instant does.
    for stride in [2, 1] {
        check_moving_traversal(stride);
    }
}

fn check_moving_traversal(stride: usize) {
    use strata::cpu::motion::{is_moving, triangle_positions};
    use strata::scene::TriangleKey;
    let mut rng = Pcg32::seed_from_u64(3);
    let mut scene = scene_of(&random_triangles(&mut rng, 2000));
    for t in scene.triangles.iter_mut().step_by(stride) {
        let mut keys = vec![TriangleKey { positions: t.positions, normals: t.normals }];
        for _ in 0..2 {
            let last = keys.last().unwrap().positions;
            let positions = last.map(|p| p + (Vec3::new(rng.random(), rng.random(), rng.random()) * 2.0 - Vec3::ONE) * 3.0);
            keys.push(TriangleKey { positions, normals: t.normals });
        }
        t.motion = keys;
    }
    let data = SceneData::new(&scene, 16, 16);
    let count = scene.triangles.len() as u32;
    let moving_slots = (0..count).filter(|&i| is_moving(&data, i)).count() as u32;
    assert_eq!(moving_slots, count / stride as u32);
    assert!((count - moving_slots..count).all(|i| is_moving(&data, i)), "moving triangles come last");
    // Each tree's leaves hold its own kind only, every slot once.
    let slots_under = |root: u32| {
        let mut slots = wide_tree_slots(&data, root);
        slots.sort();
        slots
    };
    let still = count - moving_slots;
    let [still_root, moving_root, ..] = data.params.tree_roots;
    assert_eq!(slots_under(moving_root), (still..count).collect::<Vec<_>>());
    if still > 0 {
        assert_eq!(slots_under(still_root), (0..still).collect::<Vec<_>>());
    } else {
        assert_eq!((still_root, moving_root), (strata::bvh::NO_NODE, 0));
    }
    let hits = check_against_brute_force(&data, &mut rng, true);
    assert!(hits > 5000, "the test rays should hit often ({hits})");
    // The keys: at the instant of each key the triangle is exactly there, halfway between keys
    // halfway between them.
    let moving = (0..count).find(|&i| is_moving(&data, i)).unwrap();
    let [a, b, c] = [0.0, 0.25, 0.5].map(|t| triangle_positions(&data, moving, t));
    for corner in 0..3 {
        assert!((b[corner] - (a[corner] + c[corner]) / 2.0).length() < 1e-5);
        assert_eq!(a[corner], Vec3::from_slice(&data.scene.triangle_vertices[3 * moving as usize + corner][..3]));
    }
}

#[test]
fn traversal_of_every_kind_of_triangle_matches_brute_force() {
    // Still, moving, alpha-tested (BLEND at 0.5, so about half of the hits pass) and both, in
    // four trees: at random instants, the closest hit and occlusion are those of testing every
    // triangle with the same alpha decisions.
    use strata::scene::{AlphaMode, TriangleKey};
    let mut rng = Pcg32::seed_from_u64(4);
    let mut scene = scene_of(&random_triangles(&mut rng, 2000));
    scene.materials.push(Material { alpha_mode: AlphaMode::Blend, alpha: 0.5, ..Default::default() });
    for (i, t) in scene.triangles.iter_mut().enumerate() {
        t.material = (i % 4 >= 2) as u32;
        if i % 2 == 1 {
            let offset = Vec3::new(rng.random(), rng.random(), rng.random()) * 2.0;
            t.motion = vec![TriangleKey { positions: t.positions, normals: t.normals }, TriangleKey { positions: t.positions.map(|p| p + offset), normals: t.normals }];
        }
    }
    let data = SceneData::new(&scene, 16, 16);
    assert!(data.params.tree_roots.iter().all(|&r| r != strata::bvh::NO_NODE), "{:?}", data.params.tree_roots);
    check_wide_structure(&data);
    let hits = check_against_brute_force(&data, &mut rng, true);
    // Fewer than among opaque triangles: half of these let half of their hits through.
    assert!(hits > 3000, "the test rays should hit often ({hits})");
}

#[test]
fn the_importer_refuses_the_triangles_the_bvh_cannot_address() {
    assert_eq!(strata::scene::gltf::MAX_TRIANGLES, 1 << strata::bvh::wide::LEAF_FIRST_BITS);
}
