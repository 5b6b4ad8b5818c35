// BVH traversal: closest hit for path rays, any hit for shadow rays. The tree is built on the host
// (src/bvh/) and flattened depth-first: an interior node's first child follows it.
// Rust twin: src/cpu/bvh.rs.
#import "lib/scene.wgsl"
#import "lib/intersect.wgsl"
#import "lib/motion.wgsl"
#import "lib/alpha.wgsl"
#import "lib/workgroup.wgsl"

// The host builder never makes a tree deeper than this (src/bvh/mod.rs: MAX_DEPTH), and the
// traversal pushes at most one node per level.
const BVH_STACK_SIZE: u32 = 64u;

// The traversal stack: its top eight entries live in registers (two vec4u, shifted on push and
// pop), the rest in workgroup memory, one row per invocation. A function-scope array would be
// zero-filled at every call and indexed lane by lane, which on lavapipe cost more than the
// traversal itself.
const BVH_REGISTER_ENTRIES: u32 = 8u;
var<workgroup> bvh_stack_spill: array<array<u32, BVH_STACK_SIZE - BVH_REGISTER_ENTRIES>, WORKGROUP_SIZE>;

struct TraversalStack {
    top: vec4u,   // entries size-1 .. size-4
    below: vec4u, // entries size-5 .. size-8
    size: u32,
}

fn stack_push(stack: ptr<function, TraversalStack>, lane: u32, node: u32) {
    if (*stack).size >= BVH_REGISTER_ENTRIES {
        bvh_stack_spill[lane][(*stack).size - BVH_REGISTER_ENTRIES] = (*stack).below.w;
    }
    (*stack).below = vec4u((*stack).top.w, (*stack).below.xyz);
    (*stack).top = vec4u(node, (*stack).top.xyz);
    (*stack).size++;
}

fn stack_pop(stack: ptr<function, TraversalStack>, lane: u32) -> u32 {
    let node = (*stack).top.x;
    (*stack).top = vec4u((*stack).top.yzw, (*stack).below.x);
    (*stack).below = vec4u((*stack).below.yzw, 0u);
    (*stack).size--;
    if (*stack).size >= BVH_REGISTER_ENTRIES {
        (*stack).below.w = bvh_stack_spill[lane][(*stack).size - BVH_REGISTER_ENTRIES];
    }
    return node;
}

struct ClosestHit {
    t: f32,
    b1: f32,
    b2: f32,
    triangle: u32,
}

// One tree: near child first; the far child goes on the stack only if its box is hit before the
// current closest hit. With any_hit, returns at the first hit closer than the current one.
// `moving` and `alpha` are constants at every call site, so each compiles only its own
// triangle test.
fn traverse_tree(lane: u32, ray: WatertightRay, inverse_direction: vec3f, root: u32, found: ClosestHit,
                 any_hit: bool, time: f32, moving: bool, alpha: bool) -> ClosestHit {
    var closest = found;
    let origin = ray.origin;
    var stack = TraversalStack(vec4u(0u), vec4u(0u), 0u);
    // The current node is carried along, so each node is fetched once when its box is tested.
    var node_index = root;
    var node = load_bvh_node(root);
    if intersect_aabb(origin, inverse_direction, node.bounds_min, node.bounds_max, closest.t) == F32_MAX {
        return closest;
    }
    // While-while (Aila and Laine 2009): lanes step down interior nodes together until each
    // reaches a leaf, then test their leaves together. lavapipe runs its 8 lanes in lockstep
    // through both sides of every branch, so one loop holding both the node step and the leaf
    // test would pay for both at every step. The nodes are visited in the same order.
    loop {
        loop {
            if node.count > 0u {
                break;
            }
            let first = node_index + 1u;
            let second = node.left_first;
            let a = load_bvh_node(first);
            let b = load_bvh_node(second);
            let t_first = intersect_aabb(origin, inverse_direction, a.bounds_min, a.bounds_max, closest.t);
            let t_second = intersect_aabb(origin, inverse_direction, b.bounds_min, b.bounds_max, closest.t);
            let hit_first = t_first != F32_MAX;
            let hit_second = t_second != F32_MAX;
            if hit_first && hit_second {
                let near_is_first = t_first <= t_second;
                stack_push(&stack, lane, select(first, second, near_is_first));
            }
            if hit_first && (!hit_second || t_first <= t_second) {
                node_index = first;
                node = a;
                continue;
            }
            if hit_second {
                node_index = second;
                node = b;
                continue;
            }
            if stack.size == 0u {
                return closest;
            }
            node_index = stack_pop(&stack, lane);
            node = load_bvh_node(node_index);
        }
        for (var i = node.left_first; i < node.left_first + node.count; i++) {
            var p: TriangleCorners;
            if moving {
                p = moving_positions(i, time);
            } else {
                p = still_positions(i);
            }
            let h = intersect_triangle(ray, p.v0, p.v1, p.v2, closest.t);
            if h.hit && (!alpha || stops_at(i, h.b1, h.b2, origin, inverse_direction)) {
                closest = ClosestHit(h.t, h.b1, h.b2, i);
                if any_hit {
                    return closest;
                }
            }
        }
        if stack.size == 0u {
            break;
        }
        node_index = stack_pop(&stack, lane);
        node = load_bvh_node(node_index);
    }
    return closest;
}

// Each kind of triangle's tree (src/bvh/ builds them: still, moving, alpha-tested, both) up to
// the closest hit so far. `time` (in [0, 1) across the shutter) places moving triangles
// (lib/motion.wgsl); their boxes hold them at every instant.
fn traverse_bvh(lane: u32, origin: vec3f, direction: vec3f, t_max: f32, any_hit: bool, time: f32) -> ClosestHit {
    var closest = ClosestHit(t_max, 0.0, 0.0, NO_HIT);
    if scene.triangle_count == 0u {
        return closest;
    }
    let ray = prepare_watertight_ray(origin, direction);
    let inverse_direction = safe_inverse(direction);
    let roots = scene.tree_roots;
    if roots.x != NO_NODE {
        closest = traverse_tree(lane, ray, inverse_direction, roots.x, closest, any_hit, time, false, false);
    }
    if MOTION && roots.y != NO_NODE && !(any_hit && closest.triangle != NO_HIT) {
        closest = traverse_tree(lane, ray, inverse_direction, roots.y, closest, any_hit, time, true, false);
    }
    if ALPHA && roots.z != NO_NODE && !(any_hit && closest.triangle != NO_HIT) {
        closest = traverse_tree(lane, ray, inverse_direction, roots.z, closest, any_hit, time, false, true);
    }
    if MOTION && ALPHA && roots.w != NO_NODE && !(any_hit && closest.triangle != NO_HIT) {
        closest = traverse_tree(lane, ray, inverse_direction, roots.w, closest, any_hit, time, true, true);
    }
    return closest;
}

// `lane` is the invocation's local_invocation_index (workgroups of WORKGROUP_SIZE).
fn trace_closest(lane: u32, origin: vec3f, direction: vec3f, time: f32) -> ClosestHit {
    return traverse_bvh(lane, origin, direction, F32_MAX, false, time);
}

fn trace_occluded(lane: u32, origin: vec3f, direction: vec3f, t_max: f32, time: f32) -> bool {
    return traverse_bvh(lane, origin, direction, t_max, true, time).triangle != NO_HIT;
}
