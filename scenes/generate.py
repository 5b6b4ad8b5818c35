#!/usr/bin/env python3
"""Writes the glTF scenes in this folder (standard library only): python3 scenes/generate.py

cornell-box.gltf  The Cornell box from the Cornell University Program of Computer Graphics'
                  measured data (geometry in mm, scaled to metres), lit by its ceiling area light.
cornell-box-core.gltf  The same box with core glTF materials (no KHR_materials_specular: a
                  dielectric coat of F0 0.04 and roughness 1 over each diffuse base), as Blender
                  exports it.
furnace.gltf      A closed sphere seen from its centre; albedo 0.5, emission 0.5 on both faces.
                  Analytic answer: every pixel converges to L = Le / (1 - albedo) = 1.
soft-shadows.gltf A box held 1 m above a floor under a 1.5 m square light 4 m up: umbra and
                  penumbra (tests/*/effects.rs check penumbra widths against geometry).
punctual-lights.gltf  A point light, a spot light and a directional light (KHR_lights_punctual)
                  over a floor and a wall with a pillar: inverse-square falloff, the spot's cone,
                  the parallel shadow of a light at infinity.
environment.gltf  A sphere and a box on a floor, lit by sky.exr (environment.toml).
sky.exr           A 256 x 128 latitude-longitude sky: gradient, dim ground, a small bright sun.
motion-blur.gltf  A box sliding sideways and a bar spinning a quarter turn (glTF node
                  animations, 0 to 1 s) beside a still sphere, under an area light: motion-blur.toml
                  opens the shutter for the first half second.
materials.gltf    Two rows of spheres on a floor, roughness 0.05 to 1 from left to right: gold-coloured
                  metal at the back, red plastic (a diffuse base under a specular coat) in front;
                  lit by sky.exr (materials.toml).
glass.gltf        Four glass balls on a checkered floor: thin-walled, then solid (KHR_materials_volume)
                  clear, frosted and green, lit by sky.exr (glass.toml).
mixed-difficulty.gltf  A bright wall under a large light beside a dim, shadowed corner behind a
                  partition, holding a glossy box on a glossy floor: easy and hard pixels in one
                  image, for adaptive sampling (mixed-difficulty.toml; cargo xtask bench).
slanted-edge.gltf An emitting half-plane, its edge 5 degrees off the vertical, seen head-on: the
                  edge response of each pixel filter.
thin-light.gltf   A bright bar a tenth of a pixel wide (at 48 x 48), 5 degrees off the vertical,
                  against black: the thin feature that Whitted's corners miss (thin-light.toml).
hard/cornell-tiny.gltf   The Cornell box 1e-4 times as large (0.55 mm across), at the origin.
hard/cornell-huge.gltf   The Cornell box 1e5 times as large (550 km across), moved 1e5 away.
                  Both must render like cornell-box.gltf: no acne, no light leaking into contact
                  shadows (docs/hard-cases.md).
"""
import base64, json, math, os, struct

HERE = os.path.dirname(os.path.abspath(__file__))


def gltf_document(meshes, materials, camera=None, extensions_used=(), lights=()):
    """meshes: list of (name, material index, positions [(x,y,z)], normals, indices);
    lights: list of (KHR_lights_punctual light, node without the extension). Materials are
    Lambertian (KHR_materials_specular with factor 0: no specular coat) unless marked glossy."""
    for m in materials:
        if not m.pop("glossy", False):
            m.setdefault("extensions", {})["KHR_materials_specular"] = {"specularFactor": 0}
            extensions_used = sorted(set(extensions_used) | {"KHR_materials_specular"})
    blob = bytearray()
    accessors, views, gl_meshes, nodes = [], [], [], []

    def add_view(data, target):
        while len(blob) % 4:
            blob.append(0)
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data), "target": target})
        blob.extend(data)
        return len(views) - 1

    for name, material, positions, normals, indices in meshes:
        pos_view = add_view(b"".join(struct.pack("<3f", *p) for p in positions), 34962)
        lo = [min(p[i] for p in positions) for i in range(3)]
        hi = [max(p[i] for p in positions) for i in range(3)]
        accessors.append({"bufferView": pos_view, "componentType": 5126, "count": len(positions),
                          "type": "VEC3", "min": lo, "max": hi})
        nrm_view = add_view(b"".join(struct.pack("<3f", *n) for n in normals), 34962)
        accessors.append({"bufferView": nrm_view, "componentType": 5126, "count": len(normals), "type": "VEC3"})
        idx_view = add_view(b"".join(struct.pack("<H", i) for i in indices), 34963)
        accessors.append({"bufferView": idx_view, "componentType": 5123, "count": len(indices), "type": "SCALAR"})
        a = len(accessors)
        gl_meshes.append({"name": name, "primitives": [{"attributes": {"POSITION": a - 3, "NORMAL": a - 2},
                                                        "indices": a - 1, "material": material}]})
        nodes.append({"name": name, "mesh": len(gl_meshes) - 1})

    doc = {"asset": {"version": "2.0", "generator": "strata scenes/generate.py"},
           "scene": 0, "meshes": gl_meshes, "materials": materials, "accessors": accessors,
           "bufferViews": views,
           "buffers": [{"byteLength": len(blob),
                        "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}]}
    if camera:
        doc["cameras"] = [camera["camera"]]
        nodes.append(camera["node"])
    if lights:
        doc["extensions"] = {"KHR_lights_punctual": {"lights": [light for light, _ in lights]}}
        for i, (_, node) in enumerate(lights):
            nodes.append(dict(node, extensions={"KHR_lights_punctual": {"light": i}}))
        extensions_used = list(extensions_used) + ["KHR_lights_punctual"]
    doc["nodes"] = nodes
    doc["scenes"] = [{"nodes": list(range(len(nodes)))}]
    if extensions_used:
        doc["extensionsUsed"] = list(extensions_used)
    return doc


def sub(a, b): return [a[i] - b[i] for i in range(3)]
def cross(a, b): return [a[1]*b[2] - a[2]*b[1], a[2]*b[0] - a[0]*b[2], a[0]*b[1] - a[1]*b[0]]
def dot(a, b): return sum(a[i] * b[i] for i in range(3))
def normalize(a):
    l = math.sqrt(dot(a, a)); return [x / l for x in a]


def quads_mesh(name, material, quads, facing, scale=0.01, offset=(0, 0, 0)):
    """Flat-shaded quads, each wound so its normal points along facing(quad centre)."""
    positions, normals, indices = [], [], []
    for q in quads:
        q = [[c * scale + offset[i] for i, c in enumerate(p)] for p in q]  # mm -> m by default
        n = normalize(cross(sub(q[1], q[0]), sub(q[2], q[0])))
        centre = [sum(p[i] for p in q) / 4 for i in range(3)]
        if dot(n, facing(centre)) < 0:
            q = q[::-1]
            n = [-x for x in n]
        base = len(positions)
        positions += [tuple(p) for p in q]
        normals += [tuple(n)] * 4
        indices += [base, base + 1, base + 2, base, base + 2, base + 3]
    return (name, material, positions, normals, indices)


def cornell_box(scale=0.01, offset=(0, 0, 0), core=False):
    """The box in metres by default; other scales and offsets make the hard cases. Core: its
    materials as core glTF writes them (a dielectric coat over the diffuse base, roughness 1),
    not Lambertian."""
    box_centre = [c * scale + offset[i] for i, c in enumerate([278.0, 274.4, 279.6])]
    inward = lambda c: sub(box_centre, c)
    def outward_from(points):
        centre = [sum(p[i] for p in points) / len(points) * scale + offset[i] for i in range(3)]
        return lambda c: sub(c, centre)

    floor = [[552.8, 0, 0], [0, 0, 0], [0, 0, 559.2], [549.6, 0, 559.2]]
    ceiling = [[556, 548.8, 0], [556, 548.8, 559.2], [0, 548.8, 559.2], [0, 548.8, 0]]
    back = [[549.6, 0, 559.2], [0, 0, 559.2], [0, 548.8, 559.2], [556, 548.8, 559.2]]
    green = [[0, 0, 559.2], [0, 0, 0], [0, 548.8, 0], [0, 548.8, 559.2]]
    red = [[552.8, 0, 0], [549.6, 0, 559.2], [556, 548.8, 559.2], [556, 548.8, 0]]
    light = [[343, 548.7, 227], [343, 548.7, 332], [213, 548.7, 332], [213, 548.7, 227]]
    short_block = [
        [[130, 165, 65], [82, 165, 225], [240, 165, 272], [290, 165, 114]],
        [[290, 0, 114], [290, 165, 114], [240, 165, 272], [240, 0, 272]],
        [[130, 0, 65], [130, 165, 65], [290, 165, 114], [290, 0, 114]],
        [[82, 0, 225], [82, 165, 225], [130, 165, 65], [130, 0, 65]],
        [[240, 0, 272], [240, 165, 272], [82, 165, 225], [82, 0, 225]]]
    tall_block = [
        [[423, 330, 247], [265, 330, 296], [314, 330, 456], [472, 330, 406]],
        [[423, 0, 247], [423, 330, 247], [472, 330, 406], [472, 0, 406]],
        [[472, 0, 406], [472, 330, 406], [314, 330, 456], [314, 0, 456]],
        [[314, 0, 456], [314, 330, 456], [265, 330, 296], [265, 0, 296]],
        [[265, 0, 296], [265, 330, 296], [423, 330, 247], [423, 0, 247]]]
    # Reflectances and light radiance as in pbrt's and Mitsuba's versions of the scene.
    materials = [
        {"name": "white", "pbrMetallicRoughness": {"baseColorFactor": [0.725, 0.71, 0.68, 1], "metallicFactor": 0}},
        {"name": "red", "pbrMetallicRoughness": {"baseColorFactor": [0.63, 0.065, 0.05, 1], "metallicFactor": 0}},
        {"name": "green", "pbrMetallicRoughness": {"baseColorFactor": [0.14, 0.45, 0.091, 1], "metallicFactor": 0}},
        {"name": "light", "pbrMetallicRoughness": {"baseColorFactor": [0.78, 0.78, 0.78, 1], "metallicFactor": 0},
         "emissiveFactor": [1.0, 12 / 17, 4 / 17],
         "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 17.0}}},
    ]
    for m in materials:
        m["glossy"] = core
    mesh = lambda name, material, quads, facing: quads_mesh(name, material, quads, facing, scale, offset)
    meshes = [
        mesh("floor", 0, [floor], inward),
        mesh("ceiling", 0, [ceiling], inward),
        mesh("back wall", 0, [back], inward),
        mesh("red wall", 1, [red], inward),
        mesh("green wall", 2, [green], inward),
        mesh("light", 3, [light], lambda c: [0, -1, 0]),
        mesh("short block", 0, short_block, outward_from([p for q in short_block for p in q])),
        mesh("tall block", 0, tall_block, outward_from([p for q in tall_block for p in q])),
    ]
    # Camera at (278, 273, -800) mm looking along +z; glTF cameras look along their local -z,
    # so the node turns half a turn about y.
    camera = {"camera": {"name": "cornell camera", "type": "perspective",
                         "perspective": {"yfov": math.radians(39.3077), "aspectRatio": 1.0, "znear": scale}},
              "node": {"name": "camera", "camera": 0, "rotation": [0, 1, 0, 0],
                       "translation": [c * scale + offset[i] for i, c in enumerate([278.0, 273.0, -800.0])]}}
    return gltf_document(meshes, materials, camera, ["KHR_materials_emissive_strength"])


def icosphere(subdivisions):
    t = (1 + math.sqrt(5)) / 2
    verts = [normalize(v) for v in [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t],
                                    [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]]]
    faces = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2],
             [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5],
             [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    for _ in range(subdivisions):
        midpoint = {}
        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in midpoint:
                verts.append(normalize([(verts[a][i] + verts[b][i]) / 2 for i in range(3)]))
                midpoint[key] = len(verts) - 1
            return midpoint[key]
        faces = [f for a, b, c in faces
                 for f in ([a, mid(a, b), mid(c, a)], [b, mid(b, c), mid(a, b)], [c, mid(c, a), mid(b, c)],
                           [mid(a, b), mid(b, c), mid(c, a)])]
    return verts, faces


def furnace():
    verts, faces = icosphere(3)
    # Wound so the front faces point inward, toward the camera at the centre.
    indices = [i for a, b, c in faces for i in (a, c, b)]
    normals = [tuple(-x for x in v) for v in verts]
    materials = [{"name": "grey emitter", "doubleSided": True,
                  "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1], "metallicFactor": 0},
                  "emissiveFactor": [0.5, 0.5, 0.5]}]
    camera = {"camera": {"name": "centre", "type": "perspective",
                         "perspective": {"yfov": math.radians(90), "aspectRatio": 1.0, "znear": 0.01}},
              "node": {"name": "camera", "camera": 0}}
    return gltf_document([("sphere", 0, [tuple(v) for v in verts], normals, indices)], materials, camera)


def look_from(name, eye, target, yfov_degrees, aspect=1.0):
    """A glTF camera node at eye looking at target, y up (cameras look along local -z)."""
    back = normalize(sub(eye, target))
    right = normalize(cross([0, 1, 0], back))
    up = cross(back, right)
    # Rotation matrix columns right, up, back -> quaternion (x, y, z, w).
    m = [[right[0], up[0], back[0]], [right[1], up[1], back[1]], [right[2], up[2], back[2]]]
    w = math.sqrt(max(0.0, 1 + m[0][0] + m[1][1] + m[2][2])) / 2
    q = [(m[2][1] - m[1][2]) / (4 * w), (m[0][2] - m[2][0]) / (4 * w), (m[1][0] - m[0][1]) / (4 * w), w]
    return {"camera": {"name": name, "type": "perspective",
                       "perspective": {"yfov": math.radians(yfov_degrees), "aspectRatio": aspect, "znear": 0.01}},
            "node": {"name": "camera", "camera": 0, "rotation": q, "translation": list(eye)}}


def grey(name, value, emission=None, strength=None, double_sided=False):
    m = {"name": name, "pbrMetallicRoughness": {"baseColorFactor": [value, value, value, 1], "metallicFactor": 0}}
    if emission:
        m["emissiveFactor"] = emission
    if strength:
        m["extensions"] = {"KHR_materials_emissive_strength": {"emissiveStrength": strength}}
    if double_sided:
        m["doubleSided"] = True
    return m


def box_quads(lo, hi):
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    return [[[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]], [[x0, y1, z0], [x0, y1, z1], [x1, y1, z1], [x1, y1, z0]],
            [[x0, y0, z0], [x0, y1, z0], [x1, y1, z0], [x1, y0, z0]], [[x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]],
            [[x0, y0, z0], [x0, y0, z1], [x0, y1, z1], [x0, y1, z0]], [[x1, y0, z0], [x1, y1, z0], [x1, y1, z1], [x1, y0, z1]]]


def soft_shadows():
    """A box held 1 m above a floor under a 1.5 m square light 4 m up: umbra and penumbra."""
    up = lambda c: [0, 1, 0]
    floor = [[-6, 0, -6], [6, 0, -6], [6, 0, 6], [-6, 0, 6]]
    light = [[-0.75, 4, -0.75], [0.75, 4, -0.75], [0.75, 4, 0.75], [-0.75, 4, 0.75]]
    box_centre = [0, 1.4, 0]
    meshes = [quads_mesh("floor", 0, [floor], up, scale=1),
              quads_mesh("light", 1, [light], lambda c: [0, -1, 0], scale=1),
              quads_mesh("box", 0, box_quads([-0.4, 1.0, -0.4], [0.4, 1.8, 0.4]), lambda c: sub(c, box_centre), scale=1)]
    materials = [grey("grey", 0.5), grey("light", 0.8, [1, 1, 1], 40.0)]
    camera = look_from("oblique", [0, 4.5, 6.5], [0, 0.3, 0], 45)
    return gltf_document(meshes, materials, camera, ["KHR_materials_emissive_strength"])


def punctual_lights():
    """A floor, a back wall and a pillar lit by a point light (left), a spot light (right) and a
    dim directional light from the front left (the pillar's parallel shadow)."""
    floor = [[-4, 0, -3], [4, 0, -3], [4, 0, 3], [-4, 0, 3]]
    wall = [[-4, 0, -3], [-4, 4, -3], [4, 4, -3], [4, 0, -3]]
    pillar_centre = [0, 0.6, 0.2]
    meshes = [quads_mesh("floor", 0, [floor], lambda c: [0, 1, 0], scale=1),
              quads_mesh("back wall", 0, [wall], lambda c: [0, 0, 1], scale=1),
              quads_mesh("pillar", 0, box_quads([-0.15, 0, 0.05], [0.15, 1.2, 0.35]),
                         lambda c: sub(c, pillar_centre), scale=1)]
    # The light shines along its node's -z: rotate -z onto the direction (about their cross product).
    direction = normalize([0.45, -0.6, -0.66])
    axis = normalize(cross([0, 0, -1], direction))
    half = math.acos(dot([0, 0, -1], direction)) / 2
    sun = ({"name": "sun", "type": "directional", "color": [1, 0.95, 0.85], "intensity": 0.6},
           {"name": "sun light", "rotation": [axis[0] * math.sin(half), axis[1] * math.sin(half), axis[2] * math.sin(half), math.cos(half)]})
    point = ({"name": "point", "type": "point", "color": [1, 0.85, 0.7], "intensity": 8},
             {"name": "point light", "translation": [-1.8, 1.0, -1.0]})
    spot = ({"name": "spot", "type": "spot", "color": [0.7, 0.85, 1], "intensity": 40,
             "spot": {"innerConeAngle": 0.25, "outerConeAngle": 0.45}},
            {"name": "spot light", "translation": [1.8, 3.0, -0.5], "rotation": [-math.sqrt(0.5), 0, 0, math.sqrt(0.5)]})
    camera = look_from("front", [0, 2.2, 6], [0, 1.0, -1], 50)
    return gltf_document(meshes, [grey("grey", 0.6)], camera, lights=[point, spot, sun])


def slanted_edge():
    """An emitting half-plane whose edge is 5 degrees off the vertical, seen head-on against black:
    the standard target for measuring a filter's edge response and its aliasing."""
    a = math.radians(5)
    across, along = [math.cos(a), math.sin(a), 0], [-math.sin(a), math.cos(a), 0]
    point = lambda s, t: [s * along[i] + t * across[i] + (0, 0, -10)[i] for i in range(3)]
    plane = [point(-100, 0.03), point(100, 0.03), point(100, 100), point(-100, 100)]
    meshes = [quads_mesh("half-plane", 0, [plane], lambda c: [0, 0, 1], scale=1)]
    camera = {"camera": {"name": "head-on", "type": "perspective",
                         "perspective": {"yfov": 2 * math.atan(0.1), "aspectRatio": 1.0, "znear": 0.01}},
              "node": {"name": "camera", "camera": 0}}
    return gltf_document(meshes, [grey("emitter", 0, [1, 1, 1])], camera)


def thin_light():
    """A bar 3 mm wide and 2 m long, 5 degrees off the vertical, emitting 20 against black, seen
    head-on from 10 m through a 2 m wide view: a tenth of a pixel wide at 48 x 48."""
    a = math.radians(5)
    across, along = [math.cos(a), math.sin(a), 0], [-math.sin(a), math.cos(a), 0]
    point = lambda s, t: [s * along[i] + t * across[i] + (0.013, 0, -10)[i] for i in range(3)]
    half = 0.0015
    bar = [point(-1.2, -half), point(1.2, -half), point(1.2, half), point(-1.2, half)]
    meshes = [quads_mesh("bar", 0, [bar], lambda c: [0, 0, 1], scale=1)]
    camera = {"camera": {"name": "head-on", "type": "perspective",
                         "perspective": {"yfov": 2 * math.atan(0.1), "aspectRatio": 1.0, "znear": 0.01}},
              "node": {"name": "camera", "camera": 0}}
    return gltf_document(meshes, [grey("bar", 0, [1, 1, 1], 20.0)], camera, ["KHR_materials_emissive_strength"])


def exr_zip(data):
    """OpenEXR's ZIP compression of one block: bytes split into even and odd halves, deltas
    (mod 256, offset by 128), then zlib."""
    import zlib
    t = bytearray(data[0::2] + data[1::2])
    for i in range(len(t) - 1, 0, -1):
        t[i] = (t[i] - t[i - 1] + 128) % 256
    return zlib.compress(bytes(t), 9)


def write_exr(path, width, height, pixel):
    """A scanline OpenEXR file of 32-bit float R, G, B, ZIPS-compressed (one line per block);
    pixel(x, y) -> (r, g, b), row 0 at the top."""
    def attribute(name, kind, data):
        return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(data)) + data
    channels = b"".join(c + b"\0" + struct.pack("<iB3xii", 2, 0, 1, 1) for c in (b"B", b"G", b"R")) + b"\0"
    window = struct.pack("<4i", 0, 0, width - 1, height - 1)
    header = (b"\x76\x2f\x31\x01" + struct.pack("<i", 2)
              + attribute("channels", "chlist", channels) + attribute("compression", "compression", b"\2")
              + attribute("dataWindow", "box2i", window) + attribute("displayWindow", "box2i", window)
              + attribute("lineOrder", "lineOrder", b"\0") + attribute("pixelAspectRatio", "float", struct.pack("<f", 1))
              + attribute("screenWindowCenter", "v2f", struct.pack("<2f", 0, 0))
              + attribute("screenWindowWidth", "float", struct.pack("<f", 1)) + b"\0")
    lines = []
    for y in range(height):
        row = [pixel(x, y) for x in range(width)]
        data = b"".join(struct.pack("<%df" % width, *[p[c] for p in row]) for c in (2, 1, 0))
        packed = exr_zip(data)
        if len(packed) >= len(data):
            packed = data  # a block that does not shrink is stored as it is
        lines.append(struct.pack("<ii", y, len(packed)) + packed)
    offsets, position = [], len(header) + 8 * height
    for line in lines:
        offsets.append(struct.pack("<Q", position))
        position += len(line)
    with open(path, "wb") as f:
        f.write(header + b"".join(offsets) + b"".join(lines))


def sky(x, y, width=256, height=128):
    """A clear sky: blue at the zenith whitening to the horizon, a dim ground, and a sun 35 degrees
    up toward -z and +x, 2.5 degrees in radius, 800 times the sky's radiance."""
    theta, phi = math.pi * (y + 0.5) / height, 2 * math.pi * ((x + 0.5) / width - 0.5)
    d = [math.sin(theta) * math.sin(phi), math.cos(theta), -math.sin(theta) * math.cos(phi)]
    sun = normalize([math.sin(math.radians(40)), math.tan(math.radians(35)), -math.cos(math.radians(40))])
    if dot(d, sun) > math.cos(math.radians(2.5)):
        return (800.0, 760.0, 680.0)
    if d[1] < 0:
        return (0.12, 0.1, 0.08)
    t = 1 - d[1]
    return (0.25 + 0.55 * t * t, 0.4 + 0.45 * t * t, 0.9 + 0.1 * t)


def add_animation(doc, channels):
    """Appends one animation to a document: channels of (node, path, times, values, interpolation),
    values flat (3 floats a key for translation and scale, 4 for rotation)."""
    buffer = doc["buffers"][0]
    blob = bytearray(base64.b64decode(buffer["uri"].split(",", 1)[1]))
    samplers, gl_channels = [], []
    for node, path, times, values, interpolation in channels:
        kind = "VEC4" if path == "rotation" else "VEC3"
        inputs = len(doc["accessors"])
        for data, type_, extra in [(times, "SCALAR", {"min": [min(times)], "max": [max(times)]}), (values, kind, {})]:
            while len(blob) % 4:
                blob.append(0)
            doc["bufferViews"].append({"buffer": 0, "byteOffset": len(blob), "byteLength": 4 * len(data)})
            blob.extend(struct.pack("<%df" % len(data), *data))
            count = len(times) if type_ == "SCALAR" else len(data) // (4 if kind == "VEC4" else 3)
            doc["accessors"].append(dict({"bufferView": len(doc["bufferViews"]) - 1, "componentType": 5126,
                                          "count": count, "type": type_}, **extra))
        samplers.append({"input": inputs, "output": inputs + 1, "interpolation": interpolation})
        gl_channels.append({"sampler": len(samplers) - 1, "target": {"node": node, "path": path}})
    doc.setdefault("animations", []).append({"samplers": samplers, "channels": gl_channels})
    buffer["byteLength"] = len(blob)
    buffer["uri"] = "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()


def motion_blur():
    """A box sliding 1.2 m to the right in the first second (LINEAR translation) and a bar
    spinning a quarter turn about the vertical (LINEAR rotation: slerp), beside a still sphere."""
    verts, faces = icosphere(3)
    sphere = ("still sphere", 1, [tuple(0.45 * v[i] + (0, 0.45, -0.6)[i] for i in range(3)) for v in verts],
              [tuple(v) for v in verts], [i for f in faces for i in f])
    outward = lambda p: p
    meshes = [quads_mesh("floor", 0, [[[-6, 0, -6], [6, 0, -6], [6, 0, 6], [-6, 0, 6]]], lambda p: [0, 1, 0], scale=1),
              quads_mesh("back wall", 0, [[[-6, 0, -2], [-6, 4, -2], [6, 4, -2], [6, 0, -2]]], lambda p: [0, 0, 1], scale=1),
              quads_mesh("light", 2, [[[-1, 3.5, -0.5], [1, 3.5, -0.5], [1, 3.5, 1.0], [-1, 3.5, 1.0]]], lambda p: [0, -1, 0], scale=1),
              sphere,
              quads_mesh("sliding box", 3, box_quads([-0.3, 0, -0.3], [0.3, 0.6, 0.3]), outward, scale=1),
              quads_mesh("spinning bar", 4, box_quads([-0.8, -0.08, -0.12], [0.8, 0.08, 0.12]), outward, scale=1)]
    materials = [grey("grey", 0.6), grey("white", 0.8), grey("light", 0.8, [1, 1, 1], 12.0),
                 {"name": "red", "pbrMetallicRoughness": {"baseColorFactor": [0.75, 0.15, 0.1, 1], "metallicFactor": 0}},
                 {"name": "blue", "pbrMetallicRoughness": {"baseColorFactor": [0.15, 0.3, 0.75, 1], "metallicFactor": 0}}]
    doc = gltf_document(meshes, materials, look_from("front", [0, 1.8, 5], [0, 0.6, 0], 40), ["KHR_materials_emissive_strength"])
    box, bar = 4, 5
    doc["nodes"][box]["translation"] = [-1.7, 0, 0.5]
    doc["nodes"][bar]["translation"] = [1.3, 1.0, 0.4]
    s = math.sqrt(0.5)
    add_animation(doc, [(box, "translation", [0, 1], [-1.7, 0, 0.5, -0.5, 0, 0.5], "LINEAR"),
                        (bar, "rotation", [0, 1], [0, 0, 0, 1, 0, s, 0, s], "LINEAR")])
    return doc


def materials_scene():
    """Metal (back row) and plastic (front row) spheres, roughness growing to the right."""
    verts, faces = icosphere(4)
    roughnesses = [0.05, 0.25, 0.5, 0.75, 1.0]
    meshes = [quads_mesh("floor", 0, [[[-8, 0, -8], [8, 0, -8], [8, 0, 8], [-8, 0, 8]]], lambda p: [0, 1, 0], scale=1)]
    materials = [grey("grey", 0.5)]
    r = 0.4
    for row, (kind, z) in enumerate([("metal", -0.6), ("plastic", 0.45)]):
        for i, roughness in enumerate(roughnesses):
            c = [(i - 2) * 1.0, r, z]
            if kind == "metal":
                pbr = {"baseColorFactor": [1.0, 0.78, 0.34, 1], "metallicFactor": 1, "roughnessFactor": roughness}
            else:
                pbr = {"baseColorFactor": [0.7, 0.06, 0.04, 1], "metallicFactor": 0, "roughnessFactor": roughness}
            materials.append({"name": f"{kind} {roughness}", "pbrMetallicRoughness": pbr, "glossy": True})
            meshes.append((f"{kind} {roughness}", len(materials) - 1, [tuple(c[k] + r * v[k] for k in range(3)) for v in verts],
                           [tuple(v) for v in verts], [k for f in faces for k in f]))
    return gltf_document(meshes, materials, look_from("front", [0, 3.0, 4.2], [0, 0.2, -0.1], 38, aspect=2.0))


def glass_scene():
    """Four glass balls on a checkered floor: a thin-walled one (KHR_materials_transmission alone,
    light passes unbent), then solids (KHR_materials_volume): clear, frosted (roughness 0.3) and
    green by absorption (half the red and blue left after 0.3, darker where the path inside is
    longer)."""
    verts, faces = icosphere(4)
    tiles = [(i, j) for i in range(-6, 6) for j in range(-6, 4)]
    square = lambda i, j: [[i * 0.5, 0, j * 0.5], [(i + 1) * 0.5, 0, j * 0.5], [(i + 1) * 0.5, 0, (j + 1) * 0.5], [i * 0.5, 0, (j + 1) * 0.5]]
    up = lambda c: [0, 1, 0]
    meshes = [quads_mesh("light tiles", 0, [square(i, j) for i, j in tiles if (i + j) % 2 == 0], up, scale=1),
              quads_mesh("dark tiles", 1, [square(i, j) for i, j in tiles if (i + j) % 2], up, scale=1)]
    materials = [grey("light grey", 0.7), grey("dark grey", 0.1)]
    glass = lambda name, roughness, volume: {
        "name": name, "glossy": True,
        "pbrMetallicRoughness": {"metallicFactor": 0, "roughnessFactor": roughness},
        "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1},
                       **({"KHR_materials_volume": volume} if volume else {})}}
    r = 0.4
    solid = {"thicknessFactor": 0.8}
    green = {**solid, "attenuationColor": [0.5, 0.9, 0.5], "attenuationDistance": 0.3}
    for i, m in enumerate([glass("thin-walled glass", 0, None), glass("clear glass", 0, solid),
                           glass("frosted glass", 0.3, solid), glass("green glass", 0, green)]):
        materials.append(m)
        c = [(i - 1.5) * 1.0, r, 0]
        meshes.append((m["name"], len(materials) - 1, [tuple(c[k] + r * v[k] for k in range(3)) for v in verts],
                       [tuple(v) for v in verts], [k for f in faces for k in f]))
    return gltf_document(meshes, materials, look_from("front", [0, 1.6, 3.6], [0, 0.25, 0], 40, aspect=2.0),
                         ["KHR_materials_transmission", "KHR_materials_volume"])


def mixed_difficulty():
    """Left: a wall and floor under a light (easy). Right, behind a partition: a corner the light
    reaches only by bouncing, with a glossy floor and a glossy box (hard)."""
    grey_floor = [[-3, 0, -3], [0.5, 0, -3], [0.5, 0, 1.5], [-3, 0, 1.5]]
    glossy_floor = [[0.5, 0, -3], [3, 0, -3], [3, 0, 1.5], [0.5, 0, 1.5]]
    back = [[-3, 0, -3], [-3, 3, -3], [3, 3, -3], [3, 0, -3]]
    right = [[3, 0, -3], [3, 3, -3], [3, 3, 1.5], [3, 0, 1.5]]
    partition = box_quads([0.45, 0, -3], [0.55, 2.2, -0.9])
    light = [[-2.2, 2.9, -2.6], [0.2, 2.9, -2.6], [0.2, 2.9, -1.2], [-2.2, 2.9, -1.2]]
    box_centre = [1.8, 0.35, -2.2]
    towards = lambda n: (lambda c: n)
    meshes = [quads_mesh("floor", 0, [grey_floor], towards([0, 1, 0]), scale=1),
              quads_mesh("glossy floor", 2, [glossy_floor], towards([0, 1, 0]), scale=1),
              quads_mesh("back wall", 0, [back], towards([0, 0, 1]), scale=1),
              quads_mesh("right wall", 0, [right], towards([-1, 0, 0]), scale=1),
              quads_mesh("partition", 0, partition, lambda c: sub(c, [0.5, 1.5, -1.8]), scale=1),
              quads_mesh("glossy box", 3, box_quads([1.4, 0, -2.6], [2.2, 0.7, -1.8]), lambda c: sub(c, box_centre), scale=1),
              quads_mesh("light", 1, [light], towards([0, -1, 0]), scale=1)]
    materials = [grey("grey", 0.7), grey("light", 0.8, [1, 1, 1], 5.0),
                 {"name": "glossy floor", "glossy": True,
                  "pbrMetallicRoughness": {"baseColorFactor": [0.6, 0.6, 0.65, 1], "metallicFactor": 1, "roughnessFactor": 0.3}},
                 {"name": "glossy box", "glossy": True,
                  "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.3, 0.2, 1], "metallicFactor": 0, "roughnessFactor": 0.2}}]
    camera = look_from("front", [0, 1.6, 4.5], [0, 1.1, -2], 48, aspect=4 / 3)
    return gltf_document(meshes, materials, camera, ["KHR_materials_emissive_strength"])


def environment_scene():
    """A sphere and a box on a floor, for the sky map: sun shadows and sky light."""
    verts, faces = icosphere(3)
    r, c = 0.6, [-0.8, 0.6, 0]
    sphere = ("sphere", 0, [tuple(c[i] + r * v[i] for i in range(3)) for v in verts], [tuple(v) for v in verts],
              [i for f in faces for i in f])
    box_centre = [0.9, 0.4, 0.3]
    meshes = [quads_mesh("floor", 0, [[[-8, 0, -8], [8, 0, -8], [8, 0, 8], [-8, 0, 8]]], lambda p: [0, 1, 0], scale=1),
              sphere,
              quads_mesh("box", 1, box_quads([0.5, 0, -0.1], [1.3, 0.8, 0.7]), lambda p: sub(p, box_centre), scale=1)]
    materials = [grey("grey", 0.6), grey("light grey", 0.8)]
    return gltf_document(meshes, materials, look_from("front", [0, 1.6, 4.5], [0, 0.5, 0], 40))


os.makedirs(os.path.join(HERE, "hard"), exist_ok=True)
write_exr(os.path.join(HERE, "sky.exr"), 256, 128, sky)
for name, doc in [("cornell-box", cornell_box()), ("cornell-box-core", cornell_box(core=True)), ("furnace", furnace()),
                  ("soft-shadows", soft_shadows()), ("punctual-lights", punctual_lights()),
                  ("slanted-edge", slanted_edge()), ("environment", environment_scene()),
                  ("motion-blur", motion_blur()), ("materials", materials_scene()),
                  ("mixed-difficulty", mixed_difficulty()), ("thin-light", thin_light()),
                  ("glass", glass_scene()),
                  ("hard/cornell-tiny", cornell_box(scale=1e-6)),
                  ("hard/cornell-huge", cornell_box(scale=1e3, offset=(1e5, 1e5, 1e5)))]:
    with open(os.path.join(HERE, name + ".gltf"), "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
