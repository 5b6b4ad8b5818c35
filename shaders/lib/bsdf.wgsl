// The BSDFs, evaluated and sampled about the shading normal: the Lambertian one (test harnesses),
// and the glTF material's, in either material model (scene.material_model), reading the GGX
// albedo tables (src/device_data/albedo_tables.rs) from the distribution tables.
// Rust twin: src/cpu/bsdf.rs.
#import "lib/sampling.wgsl"
#import "lib/color.wgsl"
#import "lib/scene.wgsl"
#import "lib/distribution.wgsl"

// Specialization: a scene of Lambertian surfaces alone (no metal, no specular coat) compiles no
// microfacet code; its BSDF is then exactly what the full one computes for such surfaces.
override GLOSSY: bool = true;

fn lambert_f(albedo: vec3f) -> vec3f {
    return albedo * INV_PI;
}

// Cosine-weighted direction around the shading normal; f cos / pdf is the albedo.
fn sample_lambert(normal: vec3f, u: vec2f) -> vec3f {
    return frame_to_world(frame_from_normal(normal), sample_cosine_hemisphere(u));
}

const MATERIAL_ENERGY_PRESERVING: u32 = 0u;
const MATERIAL_GLTF_SPEC: u32 = 1u;

// The albedo table's rows (roughness) and columns (sqrt of the cosine), the glass table's indices
// of refraction, rows and columns, and where they and the sampling density start
// (src/device_data/albedo_tables.rs).
const ALBEDO_ROUGHNESS_STEPS: u32 = 65u;
const ALBEDO_COSINE_STEPS: u32 = 65u;
const GLASS_IOR_STEPS: u32 = 21u;
const GLASS_ROUGHNESS_STEPS: u32 = 33u;
const GLASS_COSINE_STEPS: u32 = 33u;
const GLASS_TABLE: u32 = 4u * (ALBEDO_ROUGHNESS_STEPS * (ALBEDO_COSINE_STEPS - 1u) + ALBEDO_ROUGHNESS_STEPS - 1u);
const GLASS_AVERAGES_TEXEL: u32 = GLASS_TABLE / 4u + 2u * GLASS_IOR_STEPS * GLASS_ROUGHNESS_STEPS * (GLASS_COSINE_STEPS - 1u);
const MULTIPLE_SCATTERING_TABLE: u32 = 4u * (GLASS_AVERAGES_TEXEL + 2u * GLASS_IOR_STEPS * (GLASS_ROUGHNESS_STEPS - 1u) + GLASS_IOR_STEPS - 1u);

// glTF 2.0's metallic-roughness BSDF (the specification's appendix B): a Lambertian base under a
// dielectric GGX coat (F0 from the index of refraction, 0.04 for glTF's default 1.5, times
// KHR_materials_specular's factor), mixed by `metallic`
// with a GGX conductor tinted by the base colour, both with Schlick's Fresnel and the separable
// Smith masking-shadowing. In the energy-preserving model, the coat's albedo scales the base and
// the GGX lobes of the metal, the thin wall and the solid's interface gain Kulla and Conty's
// multiple scattering.
// Directions point away from the surface; n is the shading normal on the side of wo.
struct Bsdf {
    base_color: vec3f,
    metallic: f32,
    roughness: f32,
    specular: f32,
    // The coat's reflectance at normal incidence, per channel: ((ior - 1) / (ior + 1))^2 times
    // KHR_materials_specular's colour, at most 1.
    f0: vec3f,
    // KHR_materials_transmission: the share of the diffuse base that passes through instead.
    transmission: f32,
    // For a solid dielectric (KHR_materials_volume), the index of refraction beyond the surface
    // over the one on wo's side (the material's ior where the path enters it, 1/ior where it
    // leaves); 0 for a thin wall, which transmits without bending.
    eta: f32,
    // KHR_materials_clearcoat: a second dielectric GGX lobe over all of the above, its strength
    // and its perceptual roughness.
    clearcoat: f32,
    clearcoat_roughness: f32,
}

// GGX's alpha = roughness^2, kept off 0: the lobe of a perfect mirror is a delta that neither
// sampling nor evaluation in f32 can hold (at alpha = 1e-3 the peak of D is 3e5).
const MIN_ALPHA: f32 = 1e-3;

fn ggx_alpha(roughness: f32) -> f32 {
    return max(roughness * roughness, MIN_ALPHA);
}

fn ggx_d(alpha: f32, n_h: f32) -> f32 {
    if n_h <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    let t = n_h * n_h * (a2 - 1.0) + 1.0;
    return a2 / (PI * t * t);
}

// Smith's G1 for GGX over 2 n.x, so that the visibility term V = G1(l) G1(v) / (4 n.l n.v) is
// the product of this factor at n.l and at n.v.
fn ggx_visibility_factor(alpha: f32, n_x: f32) -> f32 {
    let a2 = alpha * alpha;
    return 1.0 / (n_x + sqrt(a2 + (1.0 - a2) * n_x * n_x));
}

fn ggx_g1(alpha: f32, n_x: f32) -> f32 {
    return 2.0 * n_x * ggx_visibility_factor(alpha, n_x);
}

fn schlick_weight(v_h: f32) -> f32 {
    let m = clamp(1.0 - v_h, 0.0, 1.0);
    let m2 = m * m;
    return m2 * m2 * m;
}

// The mirror image of a direction through the surface's plane. Transmission through a thin wall
// (KHR_materials_transmission without a volume) is the specular lobe turned to the back this way:
// a smooth pane passes light straight through.
fn mirror(n: vec3f, w: vec3f) -> vec3f {
    return w - 2.0 * dot(n, w) * n;
}

// The Fresnel reflectance of unpolarized light at a smooth dielectric interface, for a direction
// at cos_i to the normal on the near side and eta the far side's index over the near side's; 1
// under total internal reflection.
fn fresnel_dielectric(cos_i_in: f32, eta: f32) -> f32 {
    let cos_i = clamp(cos_i_in, 0.0, 1.0);
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = sqrt(1.0 - sin2_t);
    let parallel = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let perpendicular = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    return 0.5 * (parallel * parallel + perpendicular * perpendicular);
}

// The dielectric coat's reflectance at cos to the microfacet (or surface) normal, times
// KHR_materials_specular's factor: Schlick's approximation from f0, as glTF writes it, or for a
// solid dielectric the exact Fresnel of its interface, which reflects everything past the
// critical angle inside it (Schlick's, symmetric in the two sides, cannot), untinted: a solid's
// interface is its index of refraction.
fn coat_fresnel(m: Bsdf, cos: f32) -> vec3f {
    if m.eta > 0.0 {
        return vec3f(m.specular * fresnel_dielectric(cos, m.eta));
    }
    return schlick_fresnel(m, cos);
}

// Schlick's approximation of the coat's reflectance from f0, times KHR_materials_specular's factor.
fn schlick_fresnel(m: Bsdf, cos: f32) -> vec3f {
    return m.specular * (m.f0 + (vec3f(1.0) - m.f0) * schlick_weight(cos));
}

// The strongest channel: what the lobe choice weighs a coloured coat by (never starving it of
// samples), and exactly the value of an uncoloured one.
fn max_channel(c: vec3f) -> f32 {
    return max(c.x, max(c.y, c.z));
}

// The coat's reflectance at n.wo as the lobe choice estimates it: Schlick's, which stays below 1,
// so every lobe is sampled wherever it has weight. For a solid it leans on the exact Fresnel as
// the surface gets smooth (by alpha): a smooth solid does reflect everything past the critical
// angle, while a rough one's microfacets still transmit there.
fn lobe_fresnel(m: Bsdf, n_o: f32) -> f32 {
    let schlick = max_channel(schlick_fresnel(m, n_o));
    if m.eta > 0.0 {
        let alpha = ggx_alpha(m.roughness);
        return (1.0 - alpha) * min(coat_fresnel(m, n_o).x, 1.0 - 1e-3) + alpha * schlick;
    }
    return schlick;
}

// Whether light crossing the surface bends: into or out of a solid, unless the indices on its two
// sides match (eta 1, where Walter et al.'s half vector wo + eta wi vanishes for the straight path;
// such an interface is left to the thin wall's lobe, which passes light straight on).
fn refracts(m: Bsdf) -> bool {
    return m.eta > 0.0 && m.eta != 1.0;
}

// wo refracted through the microfacet of normal h (on wo's side) into the far side, whose index
// over the near side's is eta; zero under total internal reflection.
fn refract(wo: vec3f, h: vec3f, eta: f32) -> vec3f {
    let cos_i = dot(wo, h);
    let sin2_t = max(0.0, 1.0 - cos_i * cos_i) / (eta * eta);
    if sin2_t >= 1.0 {
        return vec3f(0.0);
    }
    let cos_t = sqrt(1.0 - sin2_t);
    return -wo / eta + (cos_i / eta - cos_t) * h;
}

// The microfacet normal that refracts wi into wo (Walter et al., "Microfacet Models for
// Refraction through Rough Surfaces", EGSR 2007), on wo's side of n, and in w the denominator of
// the refraction's Jacobian, (wi.h + wo.h / eta)^2; w = 0 where either direction meets the
// microfacet from behind.
fn refraction_half_vector(n: vec3f, wo: vec3f, wi: vec3f, eta: f32) -> vec4f {
    var h = normalize(wi * eta + wo);
    if dot(h, n) < 0.0 {
        h = -h;
    }
    let o_h = dot(wo, h);
    let i_h = dot(wi, h);
    if !(o_h > 0.0 && i_h < 0.0) {
        return vec4f(h, 0.0);
    }
    let denominator = i_h + o_h / eta;
    return vec4f(h, denominator * denominator);
}

// The albedo table's (E, E_w) at `roughness` and mu, bilinear in roughness and sqrt(mu): one texel
// per row.
fn ggx_albedo(roughness: f32, mu: f32) -> vec2f {
    let columns = ALBEDO_COSINE_STEPS - 1u;
    let rows = ALBEDO_ROUGHNESS_STEPS - 1u;
    let x = sqrt(clamp(mu, 0.0, 1.0)) * f32(columns);
    let j = min(u32(x), columns - 1u);
    let y = clamp(roughness, 0.0, 1.0) * f32(rows);
    let k = min(u32(y), rows - 1u);
    let t = x - f32(j);
    let a = albedo_table_texel(k * columns + j);
    let b = albedo_table_texel((k + 1u) * columns + j);
    return mix(mix(a.xy, a.zw, t), mix(b.xy, b.zw, t), y - f32(k));
}

// The table's cosine-weighted averages of (E, E_w) at `roughness`.
fn ggx_average_albedo(roughness: f32) -> vec2f {
    let columns = ALBEDO_COSINE_STEPS - 1u;
    let rows = ALBEDO_ROUGHNESS_STEPS - 1u;
    let y = clamp(roughness, 0.0, 1.0) * f32(rows);
    let k = min(u32(y), rows - 1u);
    let texel = albedo_table_texel((rows + 1u) * columns + k);
    return mix(texel.xy, texel.zw, y - f32(k));
}

// The glass table's (E, E_t) for the interface of a solid of index `ior` seen from `side` (0
// outside, 1 inside), at `roughness` and mu: trilinear in the index's sqrt(f0), roughness and
// sqrt(mu), four texels.
fn glass_albedo(side: u32, ior: f32, roughness: f32, mu: f32) -> vec2f {
    let columns = GLASS_COSINE_STEPS - 1u;
    let rows = GLASS_ROUGHNESS_STEPS - 1u;
    let x = sqrt(clamp(mu, 0.0, 1.0)) * f32(columns);
    let j = min(u32(x), columns - 1u);
    let y = clamp(roughness, 0.0, 1.0) * f32(rows);
    let k = min(u32(y), rows - 1u);
    let position = glass_ior_position(ior);
    let i = u32(position.x);
    let t = x - f32(j);
    let s = y - f32(k);
    var at = array<vec2f, 2>();
    for (var d = 0u; d < 2u; d++) {
        let first = GLASS_TABLE / 4u + ((side * GLASS_IOR_STEPS + i + d) * (rows + 1u) + k) * columns + j;
        let a = albedo_table_texel(first);
        let b = albedo_table_texel(first + columns);
        at[d] = mix(mix(a.xy, a.zw, t), mix(b.xy, b.zw, t), s);
    }
    return mix(at[0], at[1], position.y);
}

// The glass table's cosine-weighted averages of (E, E_t) for `ior` from `side`, at `roughness`.
fn glass_average_albedo(side: u32, ior: f32, roughness: f32) -> vec2f {
    let rows = GLASS_ROUGHNESS_STEPS - 1u;
    let y = clamp(roughness, 0.0, 1.0) * f32(rows);
    let k = min(u32(y), rows - 1u);
    let position = glass_ior_position(ior);
    let first = GLASS_AVERAGES_TEXEL + (side * GLASS_IOR_STEPS + u32(position.x)) * rows + k;
    let a = albedo_table_texel(first);
    let b = albedo_table_texel(first + rows);
    return mix(mix(a.xy, a.zw, y - f32(k)), mix(b.xy, b.zw, y - f32(k)), position.y);
}

// The average Fresnel reflectance of a smooth interface of index `ior` seen from outside.
fn glass_fresnel_average(ior: f32) -> f32 {
    let position = glass_ior_position(ior);
    let texel = albedo_table_texel(GLASS_AVERAGES_TEXEL + 2u * GLASS_IOR_STEPS * (GLASS_ROUGHNESS_STEPS - 1u) + u32(position.x));
    return mix(texel.x, texel.y, position.y);
}

// The glass table's index below `ior` and the fraction of the way to the next, in g = sqrt(f0) =
// (ior - 1) / (ior + 1), spaced 1 / 40 (past ior 3, the last index's entries).
fn glass_ior_position(ior: f32) -> vec2f {
    let z = clamp((ior - 1.0) / (ior + 1.0) * 40.0, 0.0, f32(GLASS_IOR_STEPS - 1u));
    let i = min(u32(z), GLASS_IOR_STEPS - 2u);
    return vec2f(f32(i), z - f32(i));
}

// A solid's side of its interface as the glass table has it, 0 outside (eta > 1) and 1 inside,
// and the solid's index of refraction.
struct GlassSide {
    side: u32,
    ior: f32,
}

fn glass_side(m: Bsdf) -> GlassSide {
    if m.eta > 1.0 {
        return GlassSide(0u, m.eta);
    }
    return GlassSide(1u, 1.0 / m.eta);
}

fn albedo_table_texel(texel: u32) -> vec4f {
    return bitcast<vec4f>(textureLoad(distributions, texel_coordinate((scene.albedo_table >> 2u) + texel)));
}

// The energy-preserving model's terms at wo (Kulla and Conty 2017), which bsdf_f, bsdf_pdf and
// the lobe choice share: the single-scattering GGX albedo at n.wo and its average (Fresnel 1),
// the colour of the coat's multiple scattering (white), the coat's albedo at n.wo and its
// average, single and multiple scattering, s (f0 E + (1 - f0) E_w) + F_ms (1 - E); for a solid's interface (1, 1, 1
// and 0 for other surfaces) its albedo at n.wo, reflection and refraction together,
// s E + (1 - s) E_t, the averages of that albedo on wo's side and on the far side, and the share
// of what it loses that its multiple-scattering lobe reflects. `enabled` is false in glTF's model.
struct EnergyTerms {
    enabled: bool,
    albedo_o: f32,
    average: f32,
    coat_scattering: vec3f,
    coat_o: vec3f,
    coat_average: vec3f,
    glass_o: f32,
    glass_average: f32,
    glass_far_average: f32,
    glass_reflected_share: f32,
}

fn energy_terms(m: Bsdf, n_o: f32) -> EnergyTerms {
    if scene.material_model == MATERIAL_GLTF_SPEC {
        return EnergyTerms(false, 1.0, 1.0, vec3f(0.0), vec3f(0.0), vec3f(0.0), 1.0, 1.0, 1.0, 0.0);
    }
    let o = ggx_albedo(m.roughness, n_o);
    let average = ggx_average_albedo(m.roughness);
    let coat_scattering = multiple_scattering_colour(coat_fresnel_average(m), average.x);
    var terms = EnergyTerms(true, o.x, average.x, coat_scattering, coat_albedo(m, o, coat_scattering), coat_albedo(m, average, coat_scattering), 1.0, 1.0, 1.0, 0.0);
    if refracts(m) {
        let g = glass_side(m);
        terms.glass_o = interface_albedo(m, glass_albedo(g.side, g.ior, m.roughness, n_o));
        terms.glass_average = interface_albedo(m, glass_average_albedo(g.side, g.ior, m.roughness));
        terms.glass_far_average = interface_albedo(m, glass_average_albedo(1u - g.side, g.ior, m.roughness));
        // Kulla and Conty's split of what the interface loses: from outside, the share that
        // reflects is the smooth interface's average Fresnel; from inside, the share that passes
        // out follows from reciprocity, (1 - x_out)(1 - E_out,avg) = ior^2 (1 - x_in)(1 - E_in,avg).
        let f_avg = m.specular * glass_fresnel_average(g.ior);
        terms.glass_reflected_share = f_avg;
        if g.side == 1u {
            terms.glass_reflected_share = 1.0 - clamp((1.0 - f_avg) * (1.0 - terms.glass_far_average) / (g.ior * g.ior * max(1.0 - terms.glass_average, 1e-6)), 0.0, 1.0);
        }
    }
    return terms;
}

// A solid interface's albedo from the glass table's (E, E_t) for KHR_materials_specular's factor
// s on its Fresnel: s E + (1 - s) E_t.
fn interface_albedo(m: Bsdf, e: vec2f) -> f32 {
    return m.specular * e.x + (1.0 - m.specular) * e.y;
}

// A Schlick coat's albedo from the table's (E, E_w), exact for any f0, plus what its
// multiple-scattering lobe of colour `scattering` returns of the 1 - E lost.
fn coat_albedo(m: Bsdf, e: vec2f, scattering: vec3f) -> vec3f {
    return m.specular * (m.f0 * e.x + (vec3f(1.0) - m.f0) * e.y) + scattering * (1.0 - e.x);
}

// Kulla and Conty's multiple-scattering lobe without its colour, (1 - E(mu_o)) (1 - E(mu_i)) /
// (pi (1 - E_avg)), with E_avg the average of the E at mu_i, which integrates over mu_i to
// exactly the 1 - E(mu_o) single scattering loses.
fn multiple_scattering(albedo_o: f32, albedo_i: f32, average_i: f32) -> f32 {
    return (1.0 - albedo_o) * (1.0 - albedo_i) / (PI * max(1.0 - average_i, 1e-6));
}

// The colour of multiple scattering (Kulla and Conty 2017): each further bounce between
// microfacets reflects the average Fresnel F_avg, so what single scattering misses returns as
// F_avg^2 E_avg / (1 - F_avg (1 - E_avg)) of it.
fn multiple_scattering_colour(f_avg: vec3f, average: f32) -> vec3f {
    return f_avg * f_avg * average / (vec3f(1.0) - f_avg * (1.0 - average));
}

// Schlick's Fresnel averaged over the hemisphere (cosine-weighted): f0 + (1 - f0) / 21.
fn schlick_fresnel_average(f0: vec3f) -> vec3f {
    return f0 + (vec3f(1.0) - f0) / 21.0;
}

// The coat's average Fresnel (Schlick's, times KHR_materials_specular's factor): the colour of
// its own multiple scattering, and the share of a thin wall's that stays on wo's side (the rest
// passes through, tinted).
fn coat_fresnel_average(m: Bsdf) -> vec3f {
    return m.specular * schlick_fresnel_average(m.f0);
}

fn thin_wall(m: Bsdf) -> bool {
    return m.eta == 0.0 && m.transmission > 0.0;
}

fn base_bsdf_f(m: Bsdf, n: vec3f, wo: vec3f, wi: vec3f) -> vec3f {
    let n_o = dot(n, wo);
    let n_i = dot(n, wi);
    if n_o <= 0.0 || n_i == 0.0 {
        return vec3f(0.0);
    }
    if n_i < 0.0 {
        if !GLOSSY || m.transmission == 0.0 {
            return vec3f(0.0);
        }
        // What the coat lets through, tinted by the base colour: into the mirrored lobe through
        // a thin wall, into a solid by Walter et al.'s BTDF (with the separable Smith term,
        // D G1 G1 = 4 D V V n.wo |n.wi|) divided by eta^2, as radiance is compressed into the
        // denser side (Veach 1997, 5.2).
        let alpha = ggx_alpha(m.roughness);
        let visibility = ggx_visibility_factor(alpha, -n_i) * ggx_visibility_factor(alpha, n_o);
        let through = (1.0 - m.metallic) * m.transmission * m.base_color;
        if refracts(m) {
            let refraction = refraction_half_vector(n, wo, wi, m.eta);
            var single = 0.0;
            if refraction.w != 0.0 {
                let h = refraction.xyz;
                single = (1.0 - coat_fresnel(m, dot(wo, h)).x) * ggx_d(alpha, dot(n, h)) * 4.0 * visibility * abs(dot(wi, h) * dot(wo, h)) / refraction.w;
            }
            // Kulla and Conty's lobe, the share of it that passes through.
            var scattered = 0.0;
            let t = energy_terms(m, n_o);
            if t.enabled {
                let g = glass_side(m);
                let far_i = interface_albedo(m, glass_albedo(1u - g.side, g.ior, m.roughness, -n_i));
                scattered = (1.0 - t.glass_reflected_share) * multiple_scattering(t.glass_o, far_i, t.glass_far_average);
            }
            return through * (single + scattered) / (m.eta * m.eta);
        }
        let h = normalize(wo + mirror(n, wi));
        let lobe = ggx_d(alpha, dot(n, h)) * visibility;
        // Kulla and Conty's lobe, the share of it that passes through.
        var scattered = vec3f(0.0);
        if thin_wall(m) {
            let t = energy_terms(m, n_o);
            if t.enabled {
                scattered = (1.0 - coat_fresnel_average(m)) * multiple_scattering(t.albedo_o, ggx_albedo(m.roughness, -n_i).x, t.average);
            }
        }
        return through * ((1.0 - coat_fresnel(m, dot(wo, h))) * lobe + scattered);
    }
    if !GLOSSY {
        return lambert_f(m.base_color);
    }
    let h = normalize(wo + wi);
    let v_h = dot(wo, h);
    let alpha = ggx_alpha(m.roughness);
    let specular = ggx_d(alpha, dot(n, h)) * ggx_visibility_factor(alpha, n_i) * ggx_visibility_factor(alpha, n_o);
    let w = schlick_weight(v_h);
    let f_dielectric = coat_fresnel(m, v_h);
    var metal = (m.base_color + (vec3f(1.0) - m.base_color) * w) * specular;
    var dielectric = f_dielectric * specular;
    let diffuse = lambert_f((1.0 - m.transmission) * m.base_color);
    let t = energy_terms(m, n_o);
    if !t.enabled {
        // glTF's appendix B: the coat's Fresnel at the half vector mixes the base and the coat.
        dielectric += (vec3f(1.0) - f_dielectric) * diffuse;
    } else {
        let albedo_i = ggx_albedo(m.roughness, n_i);
        dielectric += diffuse_weight(t, coat_albedo(m, albedo_i, t.coat_scattering)) * diffuse;
        let lost = multiple_scattering(t.albedo_o, albedo_i.x, t.average);
        metal += multiple_scattering_colour(schlick_fresnel_average(m.base_color), t.average) * lost;
        // The coat's own over the base; a thin wall's, split between its sides.
        dielectric += (1.0 - m.transmission) * t.coat_scattering * lost;
        if thin_wall(m) {
            dielectric += m.transmission * coat_fresnel_average(m) * lost;
        }
        if refracts(m) {
            let g = glass_side(m);
            let glass_i = interface_albedo(m, glass_albedo(g.side, g.ior, m.roughness, n_i));
            dielectric += m.transmission * t.glass_reflected_share * multiple_scattering(t.glass_o, glass_i, t.glass_average);
        }
    }
    return (1.0 - m.metallic) * dielectric + m.metallic * metal;
}

// What the coat lets through to the diffuse base and back out, by albedo scaling (Kulla and Conty
// 2017): (1 - E_coat(mu_o)) (1 - E_coat(mu_i)) / (1 - E_coat_avg), reciprocal, and returning to a
// white base exactly the 1 - E_coat(mu_o) that the coat does not reflect.
fn diffuse_weight(t: EnergyTerms, coat_i: vec3f) -> vec3f {
    return (vec3f(1.0) - t.coat_o) * (vec3f(1.0) - coat_i) / max(vec3f(1.0) - t.coat_average, vec3f(1e-6));
}

// Whether the surface reflects or transmits anything at all.
fn reflects(m: Bsdf) -> bool {
    return any(m.base_color != vec3f(0.0)) || m.metallic > 0.0 || m.specular > 0.0 || m.clearcoat > 0.0;
}

struct LobeProbabilities {
    specular: f32,
    transmission: f32,
    // Kulla and Conty's lobe on wo's side, and behind a thin wall or a solid's interface.
    multiple_scattering: f32,
    multiple_scattering_through: f32,
    // The cosine-weighted diffuse base takes the rest.
}

fn diffuse_probability(p: LobeProbabilities) -> f32 {
    return max(1.0 - p.specular - p.transmission - p.multiple_scattering - p.multiple_scattering_through, 0.0);
}

// How often each lobe is sampled, from wo alone: each lobe's weight estimated with the Fresnel
// term at n.wo.
fn lobe_probabilities(m: Bsdf, n_o: f32, t: EnergyTerms) -> LobeProbabilities {
    if !GLOSSY {
        return LobeProbabilities(0.0, 0.0, 0.0, 0.0);
    }
    let w = schlick_weight(n_o);
    let f_dielectric = lobe_fresnel(m, n_o);
    let specular = (1.0 - m.metallic) * f_dielectric + m.metallic * luminance(m.base_color + (vec3f(1.0) - m.base_color) * w);
    let through = (1.0 - m.metallic) * (1.0 - f_dielectric) * luminance(m.base_color);
    let diffuse = through * (1.0 - m.transmission);
    let transmission = through * m.transmission;
    var scattered = 0.0;
    var scattered_through = 0.0;
    if t.enabled {
        let lost = 1.0 - t.albedo_o;
        scattered = m.metallic * luminance(multiple_scattering_colour(schlick_fresnel_average(m.base_color), t.average)) * lost;
        scattered += (1.0 - m.metallic) * (1.0 - m.transmission) * max_channel(t.coat_scattering) * lost;
        // What a thin wall or a solid's interface loses, split between its two sides.
        var share = 0.0;
        var wall = 0.0;
        if thin_wall(m) {
            share = max_channel(coat_fresnel_average(m));
            wall = lost;
        } else if refracts(m) {
            share = t.glass_reflected_share;
            wall = 1.0 - t.glass_o;
        }
        wall *= (1.0 - m.metallic) * m.transmission;
        scattered += wall * share;
        scattered_through = wall * (1.0 - share) * luminance(m.base_color);
    }
    let total = specular + diffuse + transmission + scattered + scattered_through;
    if total <= 0.0 {
        return LobeProbabilities(0.0, 0.0, 0.0, 0.0);
    }
    return LobeProbabilities(specular / total, transmission / total, scattered / total, scattered_through / total);
}

// Kulla and Conty's lobe sampled, about +z: x = sqrt(mu_i) by the albedo table's density for the
// row nearest `roughness` (it follows the lobe times the cosine; a solid's lobes, on either side,
// are sampled by it too, close in shape), phi uniformly.
fn sample_multiple_scattering(roughness: f32, u: vec2f) -> vec3f {
    let x = sample_piecewise_constant(multiple_scattering_row(roughness), u.x).x;
    let mu = x * x;
    let s = sqrt(max(0.0, 1.0 - mu * mu));
    let phi = 2.0 * PI * u.y;
    return vec3f(s * cos(phi), s * sin(phi), mu);
}

// Its density over solid angle at mu_i, p(x) / (4 pi x): d mu = 2 x dx, and phi spreads it over 2 pi.
fn multiple_scattering_pdf(roughness: f32, mu: f32) -> f32 {
    let x = sqrt(max(mu, 0.0));
    if x == 0.0 {
        return 0.0;
    }
    return piecewise_constant_pdf(multiple_scattering_row(roughness), x) / (4.0 * PI * x);
}

fn multiple_scattering_row(roughness: f32) -> u32 {
    let k = u32(round(clamp(roughness, 0.0, 1.0) * f32(ALBEDO_ROUGHNESS_STEPS - 1u)));
    return piecewise_2d_conditional(scene.albedo_table + MULTIPLE_SCATTERING_TABLE, k);
}

// GGX's distribution of visible normals, sampled as Heitz ("Sampling the GGX Distribution of
// Visible Normals", JCGT 2018) does: wo in the shading frame, stretched to the hemisphere
// configuration, a point on the projected disk, back to the ellipsoid.
fn sample_ggx_visible_normal(alpha: f32, wo: vec3f, u: vec2f) -> vec3f {
    let vh = normalize(vec3f(alpha * wo.x, alpha * wo.y, wo.z));
    let lensq = vh.x * vh.x + vh.y * vh.y;
    var t1 = vec3f(1.0, 0.0, 0.0);
    if lensq > 0.0 {
        t1 = vec3f(-vh.y, vh.x, 0.0) / sqrt(lensq);
    }
    let t2 = cross(vh, t1);
    let r = sqrt(u.x);
    let phi = 2.0 * PI * u.y;
    let p1 = r * cos(phi);
    let s = 0.5 * (1.0 + vh.z);
    let p2 = (1.0 - s) * sqrt(max(0.0, 1.0 - p1 * p1)) + s * r * sin(phi);
    let nh = p1 * t1 + p2 * t2 + sqrt(max(0.0, 1.0 - p1 * p1 - p2 * p2)) * vh;
    return normalize(vec3f(alpha * nh.x, alpha * nh.y, max(0.0, nh.z)));
}

// The density of wi: the lobes' mixture, the specular one by visible normals,
// D_wo(h) / (4 wo.h) = G1(wo) D(h) / (4 n.wo), the transmitted one the same at wi's mirror image
// through a thin wall, and into a solid D_wo(h) times the refraction's Jacobian
// |wi.h| / (wi.h + wo.h / eta)^2.
fn base_bsdf_pdf(m: Bsdf, n: vec3f, wo: vec3f, wi: vec3f) -> f32 {
    let n_o = dot(n, wo);
    let n_i = dot(n, wi);
    if n_o <= 0.0 || n_i == 0.0 {
        return 0.0;
    }
    if !GLOSSY {
        return select(0.0, cosine_hemisphere_pdf(n_i), n_i > 0.0);
    }
    let p = lobe_probabilities(m, n_o, energy_terms(m, n_o));
    let alpha = ggx_alpha(m.roughness);
    if n_i < 0.0 {
        var scattered = 0.0;
        if p.multiple_scattering_through > 0.0 {
            scattered = p.multiple_scattering_through * multiple_scattering_pdf(m.roughness, -n_i);
        }
        if refracts(m) {
            let refraction = refraction_half_vector(n, wo, wi, m.eta);
            if refraction.w == 0.0 {
                return scattered;
            }
            let h = refraction.xyz;
            return p.transmission * ggx_g1(alpha, n_o) * ggx_d(alpha, dot(n, h)) * dot(wo, h) / n_o * abs(dot(wi, h)) / refraction.w + scattered;
        }
        let h = normalize(wo + mirror(n, wi));
        return p.transmission * ggx_g1(alpha, n_o) * ggx_d(alpha, dot(n, h)) / (4.0 * n_o) + scattered;
    }
    let h = normalize(wo + wi);
    let specular = ggx_g1(alpha, n_o) * ggx_d(alpha, dot(n, h)) / (4.0 * n_o);
    var scattered = 0.0;
    if p.multiple_scattering > 0.0 {
        scattered = p.multiple_scattering * multiple_scattering_pdf(m.roughness, n_i);
    }
    return p.specular * specular + scattered + diffuse_probability(p) * cosine_hemisphere_pdf(n_i);
}

// A direction by the lobes' mixture: `u_lobe` picks the lobe, `u` places the direction in it.
// Zero where the specular reflection of a grazing wo would go below the surface.
fn sample_base_bsdf(m: Bsdf, n: vec3f, wo: vec3f, u_lobe: f32, u: vec2f) -> vec3f {
    let frame = frame_from_normal(n);
    let n_o = dot(n, wo);
    if n_o <= 0.0 {
        return vec3f(0.0);
    }
    if GLOSSY {
        let p = lobe_probabilities(m, n_o, energy_terms(m, n_o));
        if u_lobe < p.specular + p.transmission {
            let local_wo = vec3f(dot(frame.tangent, wo), dot(frame.bitangent, wo), n_o);
            let h = frame_to_world(frame, sample_ggx_visible_normal(ggx_alpha(m.roughness), local_wo, u));
            if u_lobe >= p.specular && refracts(m) {
                let refracted = refract(wo, h, m.eta);
                return select(vec3f(0.0), refracted, dot(n, refracted) < 0.0);
            }
            let wi = 2.0 * dot(wo, h) * h - wo;
            if dot(n, wi) <= 0.0 {
                return vec3f(0.0);
            }
            if u_lobe >= p.specular {
                return mirror(n, wi);
            }
            return wi;
        }
        let reflected = p.specular + p.transmission + p.multiple_scattering;
        if u_lobe < reflected + p.multiple_scattering_through {
            let wi = frame_to_world(frame, sample_multiple_scattering(m.roughness, u));
            return select(wi, mirror(n, wi), u_lobe >= reflected);
        }
    }
    return frame_to_world(frame, sample_cosine_hemisphere(u));
}

// KHR_materials_clearcoat: a dielectric of index 1.5 (F0 0.04, Schlick's Fresnel) with its own
// GGX roughness, over the base material (base_bsdf_f). Without a clearcoat the BSDF is the
// base's, bit for bit.
const CLEARCOAT_F0: f32 = 0.04;

fn clearcoat_fresnel(cos: f32) -> f32 {
    return CLEARCOAT_F0 + (1.0 - CLEARCOAT_F0) * schlick_weight(cos);
}

// The clearcoat's single-scattering albedo at mu (from the table's (E, E_w), exact for Schlick's
// Fresnel), and its average over the hemisphere.
fn clearcoat_albedo(m: Bsdf, mu: f32) -> f32 {
    let e = ggx_albedo(m.clearcoat_roughness, mu);
    return m.clearcoat * (CLEARCOAT_F0 * e.x + (1.0 - CLEARCOAT_F0) * e.y);
}

fn clearcoat_average_albedo(m: Bsdf) -> f32 {
    let e = ggx_average_albedo(m.clearcoat_roughness);
    return m.clearcoat * (CLEARCOAT_F0 * e.x + (1.0 - CLEARCOAT_F0) * e.y);
}

// The energy-preserving model's share of light the clearcoat passes to the base and back out,
// by albedo scaling as the specular coat over the diffuse base: (1 - A(mu_o)) (1 - A(mu_i)) /
// (1 - A_avg), reciprocal, so a white Lambertian base under it returns exactly the 1 - A(mu_o)
// its lobe does not reflect.
fn clearcoat_albedo_scaling(m: Bsdf, n_o: f32, n_i: f32) -> f32 {
    return (1.0 - clearcoat_albedo(m, n_o)) * (1.0 - clearcoat_albedo(m, n_i)) / max(1.0 - clearcoat_average_albedo(m), 1e-6);
}

// What the clearcoat passes to the base's reflection: its albedo scaling, or as glTF writes it,
// 1 - clearcoat F(v.h).
fn under_clearcoat(m: Bsdf, n_o: f32, n_i: f32, v_h: f32) -> f32 {
    if scene.material_model == MATERIAL_GLTF_SPEC {
        return 1.0 - m.clearcoat * clearcoat_fresnel(v_h);
    }
    return clearcoat_albedo_scaling(m, n_o, n_i);
}

// What passes through the clearcoat both ways into what the base transmits (|n.wi| for n_i):
// its albedo scaling, or as glTF would, its Fresnel at each.
fn through_clearcoat(m: Bsdf, n_o: f32, n_i: f32) -> f32 {
    if scene.material_model == MATERIAL_GLTF_SPEC {
        return (1.0 - m.clearcoat * clearcoat_fresnel(n_o)) * (1.0 - m.clearcoat * clearcoat_fresnel(n_i));
    }
    return clearcoat_albedo_scaling(m, n_o, n_i);
}

// How often the clearcoat lobe is sampled: its Fresnel weight at n.wo; the base takes the rest.
fn clearcoat_probability(m: Bsdf, n_o: f32) -> f32 {
    return m.clearcoat * clearcoat_fresnel(n_o);
}

fn bsdf_f(m: Bsdf, n: vec3f, wo: vec3f, wi: vec3f) -> vec3f {
    let base = base_bsdf_f(m, n, wo, wi);
    let n_o = dot(n, wo);
    let n_i = dot(n, wi);
    if !GLOSSY || m.clearcoat == 0.0 || n_o <= 0.0 || n_i == 0.0 {
        return base;
    }
    if n_i < 0.0 {
        return through_clearcoat(m, n_o, -n_i) * base;
    }
    let h = normalize(wo + wi);
    let v_h = dot(wo, h);
    let alpha = ggx_alpha(m.clearcoat_roughness);
    let coat = m.clearcoat * clearcoat_fresnel(v_h) * ggx_d(alpha, dot(n, h)) * ggx_visibility_factor(alpha, n_i) * ggx_visibility_factor(alpha, n_o);
    return vec3f(coat) + under_clearcoat(m, n_o, n_i, v_h) * base;
}

// The clearcoat's lobe by its visible normals, mixed with the base's density.
fn bsdf_pdf(m: Bsdf, n: vec3f, wo: vec3f, wi: vec3f) -> f32 {
    let base = base_bsdf_pdf(m, n, wo, wi);
    let n_o = dot(n, wo);
    let n_i = dot(n, wi);
    if !GLOSSY || m.clearcoat == 0.0 || n_o <= 0.0 || n_i == 0.0 {
        return base;
    }
    let c = clearcoat_probability(m, n_o);
    var coat = 0.0;
    if n_i > 0.0 {
        let alpha = ggx_alpha(m.clearcoat_roughness);
        coat = ggx_g1(alpha, n_o) * ggx_d(alpha, dot(n, normalize(wo + wi))) / (4.0 * n_o);
    }
    return c * coat + (1.0 - c) * base;
}

// `u_lobe` below the clearcoat's probability samples its lobe; the rest, rescaled to [0, 1),
// the base's lobes.
fn sample_bsdf(m: Bsdf, n: vec3f, wo: vec3f, u_lobe: f32, u: vec2f) -> vec3f {
    let n_o = dot(n, wo);
    if !GLOSSY || m.clearcoat == 0.0 || n_o <= 0.0 {
        return sample_base_bsdf(m, n, wo, u_lobe, u);
    }
    let c = clearcoat_probability(m, n_o);
    if u_lobe >= c {
        return sample_base_bsdf(m, n, wo, (u_lobe - c) / (1.0 - c), u);
    }
    let frame = frame_from_normal(n);
    let local_wo = vec3f(dot(frame.tangent, wo), dot(frame.bitangent, wo), n_o);
    let h = frame_to_world(frame, sample_ggx_visible_normal(ggx_alpha(m.clearcoat_roughness), local_wo, u));
    let wi = 2.0 * dot(wo, h) * h - wo;
    return select(vec3f(0.0), wi, dot(n, wi) > 0.0);
}
