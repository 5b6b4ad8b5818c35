// BVH traversal: closest hit for path rays, any hit for shadow rays, in the eight-wide tree the host
// builds (src/bvh/wide.rs).
// Rust twin: src/cpu/bvh.rs.
#import "lib/scene.wgsl"
#import "lib/intersect.wgsl"
#import "lib/motion.wgsl"
#import "lib/alpha.wgsl"
#import "lib/workgroup.wgsl"

// The host keeps every tree within this many stack entries (src/bvh/wide.rs, MAX_DEPTH).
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

// Child references (src/bvh/wide.rs): a leaf's has this bit, its first triangle slot in the low
// 27 bits and its count less one in the four above; a node's is its index.
const LEAF: u32 = 0x80000000u;
const LEAF_FIRST_BITS: u32 = 27u;
const EMPTY_CHILD: u32 = 0xffffffffu;

// A child and the distance to its box (F32_MAX where missed).
struct Candidate {
    t: f32,
    child: u32,
}

// A sorting network's step: puts the nearer of a and b first (a first on a tie).
fn order_pair(a: ptr<function, Candidate>, b: ptr<function, Candidate>) {
    let x = *a;
    let y = *b;
    let swap = y.t < x.t;
    *a = Candidate(select(x.t, y.t, swap), select(x.child, y.child, swap));
    *b = Candidate(select(y.t, x.t, swap), select(y.child, x.child, swap));
}

fn child_candidate(node: ChildQuad, k: u32, origin: vec3f, inverse_direction: vec3f, t_max: f32) -> Candidate {
    let lo = vec3f(node.min_x[k], node.min_y[k], node.min_z[k]);
    let hi = vec3f(node.max_x[k], node.max_y[k], node.max_z[k]);
    let t = intersect_aabb(origin, inverse_direction, lo, hi, t_max);
    return Candidate(select(t, F32_MAX, node.children[k] == EMPTY_CHILD), node.children[k]);
}

// One tree from its root node: the children whose boxes are hit before the current closest hit,
// nearest first (the rest go on the stack, farthest deepest). With any_hit, returns at the first
// hit closer than the current one. `moving` and `alpha` are constants at every call site, so
// each compiles only its own triangle test.
fn traverse_tree(lane: u32, ray: WatertightRay, inverse_direction: vec3f, root: u32, found: ClosestHit,
                 any_hit: bool, time: f32, moving: bool, alpha: bool) -> ClosestHit {
    var closest = found;
    let origin = ray.origin;
    var stack = TraversalStack(vec4u(0u), vec4u(0u), 0u);
    var current = root;
    // While-while (Aila and Laine 2009): lanes step down nodes together until each one's current
    // child is a leaf, then test their leaves together. lavapipe runs its 8 lanes in lockstep
    // through both sides of every branch, so one loop holding both the node step and the leaf
    // test would pay for both at every step.
    loop {
        loop {
            if (current & LEAF) != 0u {
                break;
            }
            let quad0 = load_child_quad(current, 0u);
            let quad1 = load_child_quad(current, 1u);
            var c0 = child_candidate(quad0, 0u, origin, inverse_direction, closest.t);
            var c1 = child_candidate(quad0, 1u, origin, inverse_direction, closest.t);
            var c2 = child_candidate(quad0, 2u, origin, inverse_direction, closest.t);
            var c3 = child_candidate(quad0, 3u, origin, inverse_direction, closest.t);
            var c4 = child_candidate(quad1, 0u, origin, inverse_direction, closest.t);
            var c5 = child_candidate(quad1, 1u, origin, inverse_direction, closest.t);
            var c6 = child_candidate(quad1, 2u, origin, inverse_direction, closest.t);
            var c7 = child_candidate(quad1, 3u, origin, inverse_direction, closest.t);
            // Knuth's 19-step network for eight (src/cpu/bvh.rs: SORTING_NETWORK).
            order_pair(&c0, &c2); order_pair(&c1, &c3); order_pair(&c4, &c6); order_pair(&c5, &c7);
            order_pair(&c0, &c4); order_pair(&c1, &c5); order_pair(&c2, &c6); order_pair(&c3, &c7);
            order_pair(&c0, &c1); order_pair(&c2, &c3); order_pair(&c4, &c5); order_pair(&c6, &c7);
            order_pair(&c2, &c4); order_pair(&c3, &c5);
            order_pair(&c1, &c4); order_pair(&c3, &c6);
            order_pair(&c1, &c2); order_pair(&c3, &c4); order_pair(&c5, &c6);
            // The hits are now first: the farther ones go on the stack, the nearest is next.
            if c7.t != F32_MAX { stack_push(&stack, lane, c7.child); }
            if c6.t != F32_MAX { stack_push(&stack, lane, c6.child); }
            if c5.t != F32_MAX { stack_push(&stack, lane, c5.child); }
            if c4.t != F32_MAX { stack_push(&stack, lane, c4.child); }
            if c3.t != F32_MAX { stack_push(&stack, lane, c3.child); }
            if c2.t != F32_MAX { stack_push(&stack, lane, c2.child); }
            if c1.t != F32_MAX { stack_push(&stack, lane, c1.child); }
            if c0.t != F32_MAX {
                current = c0.child;
                continue;
            }
            if stack.size == 0u {
                return closest;
            }
            current = stack_pop(&stack, lane);
        }
        let first = current & ((1u << LEAF_FIRST_BITS) - 1u);
        let count = ((current >> LEAF_FIRST_BITS) & 0xfu) + 1u;
        for (var i = first; i < first + count; i++) {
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
        current = stack_pop(&stack, lane);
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
