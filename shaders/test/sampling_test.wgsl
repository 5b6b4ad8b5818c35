// Test harness: every warp of lib/sampling.wgsl and lib/distribution.wgsl on given inputs. Input
// (warp, u.x, u.y, parameter) as bits; output two vec4f per input: (point or direction, pdf) and
// (the inverse's u, an extra value, 0). Warp numbers as in tests/common/warps.rs; beside them the
// helpers tested at their singular points (tests/common/warps.rs): 100 the power heuristic of
// (u.x, u.y), 101 the area-to-solid-angle density of (pdf u.x, distance squared u.y, cosine
// parameter), 102 the frame of the normal in the input's last three words (tangent, bitangent).
#import "lib/sampling.wgsl"
#import "lib/distribution.wgsl"

@group(0) @binding(0) var<storage, read> inputs: array<vec4u>;
@group(0) @binding(1) var<storage, read_write> outputs: array<vec4f>;

@compute @workgroup_size(64)
fn sampling_test(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= arrayLength(&inputs) {
        return;
    }
    let input = inputs[id.x];
    let u = bitcast<vec2f>(input.yz);
    let parameter = bitcast<f32>(input.w);
    var sample = vec4f(0.0);
    var inverse = vec4f(0.0);
    switch input.x {
        case 0u: {
            let p = sample_disk_polar_naive(u);
            sample = vec4f(p, 0.0, disk_polar_naive_pdf(p));
            inverse = vec4f(invert_disk_polar_naive(p), 0.0, 0.0);
        }
        case 1u: {
            let p = sample_disk_polar(u);
            sample = vec4f(p, 0.0, uniform_disk_pdf(p));
            inverse = vec4f(invert_disk_polar(p), 0.0, 0.0);
        }
        case 2u: {
            let p = sample_concentric_disk(u);
            sample = vec4f(p, 0.0, uniform_disk_pdf(p));
            inverse = vec4f(invert_concentric_disk(p), 0.0, 0.0);
        }
        case 3u: {
            let r = sample_disk_rejection(u, input.w);
            sample = vec4f(r.point, 0.0, uniform_disk_pdf(r.point));
            inverse = vec4f(0.0, 0.0, f32(r.candidates), 0.0);
        }
        case 4u: {
            let b = sample_uniform_triangle(u);
            sample = vec4f(b, uniform_triangle_pdf(b));
            inverse = vec4f(invert_uniform_triangle(b), 0.0, 0.0);
        }
        case 5u: {
            let x = sample_power(u.x, parameter);
            sample = vec4f(x, 0.0, 0.0, power_pdf(x, parameter));
            inverse = vec4f(invert_power(x, parameter), 0.0, 0.0, 0.0);
        }
        case 6u: {
            let s = sample_piecewise_constant(0u, u.x);
            sample = vec4f(s.x, f32(s.piece), 0.0, s.pdf);
            inverse = vec4f(invert_piecewise_constant(0u, s.x), 0.0, piecewise_constant_pdf(0u, s.x), 0.0);
        }
        case 7u: {
            let s = sample_discrete(0u, u.x);
            sample = vec4f(f32(s.index), 0.0, 0.0, s.probability);
        }
        case 8u: {
            let s = sample_alias(0u, u);
            sample = vec4f(f32(s.index), 0.0, 0.0, s.probability);
        }
        case 9u: {
            let w = sample_uniform_sphere(u);
            sample = vec4f(w, uniform_sphere_pdf());
            inverse = vec4f(invert_uniform_sphere(w), 0.0, 0.0);
        }
        case 10u: {
            let w = sample_uniform_hemisphere(u);
            sample = vec4f(w, uniform_hemisphere_pdf(w));
            inverse = vec4f(invert_uniform_hemisphere(w), 0.0, 0.0);
        }
        case 11u: {
            let w = sample_cosine_hemisphere(u);
            sample = vec4f(w, cosine_hemisphere_pdf(w.z));
            inverse = vec4f(invert_cosine_hemisphere(w), 0.0, 0.0);
        }
        case 12u: {
            let w = sample_uniform_cone(u, parameter);
            sample = vec4f(w, uniform_cone_pdf(parameter));
            inverse = vec4f(invert_uniform_cone(w, parameter), 0.0, 0.0);
        }
        case 100u: {
            sample = vec4f(power_heuristic(u.x, u.y), 0.0, 0.0, 0.0);
        }
        case 101u: {
            sample = vec4f(area_to_solid_angle_pdf(u.x, u.y, parameter), 0.0, 0.0, 0.0);
        }
        case 102u: {
            let frame = frame_from_normal(bitcast<vec3f>(input.yzw));
            sample = vec4f(frame.tangent, 0.0);
            inverse = vec4f(frame.bitangent, 0.0);
        }
        default: {
            sample = vec4f(-1.0);
        }
    }
    outputs[2u * id.x] = sample;
    outputs[2u * id.x + 1u] = inverse;
}
